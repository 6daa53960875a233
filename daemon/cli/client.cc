// SPDX-License-Identifier: Apache-2.0
// armmon client / repl --connect (docs/protocol.md).
#include "daemon/cli/client.h"

#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <algorithm>
#include <cmath>
#include <csignal>
#include <memory>
#include <sstream>
#include <regex>
#include <string>
#include <vector>

#include <editline/readline.h>  // libedit (BSD): line editing, history, completion

#include "daemon/cli/token_file.h"
#include "daemon/cli/command_line.h"
#include "protocol/sexp_framer.h"
#include "protocol/sexp_view.h"

namespace armmon::daemon {
namespace {

struct Endpoint {
  std::string host = "127.0.0.1";
  std::string port = std::to_string(kDefaultPort);
  std::string token_file;
  std::string unix_path;  // the daemon's Unix socket (serve --unix) instead of TCP
  std::string name() const { return unix_path.empty() ? host + ":" + port : unix_path; }
};

int connect_to(const Endpoint& e) {
  if (!e.unix_path.empty()) {
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    if (e.unix_path.size() >= sizeof a.sun_path) {
      errno = ENAMETOOLONG;
      return -1;
    }
    e.unix_path.copy(a.sun_path, e.unix_path.size());
    const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (fd >= 0 && ::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0) return fd;
    const int saved = errno;
    if (fd >= 0) ::close(fd);
    errno = saved;
    return -1;
  }
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* found = nullptr;
  if (getaddrinfo(e.host.c_str(), e.port.c_str(), &hints, &found) != 0) return -1;
  int fd = -1;
  for (addrinfo* a = found; a; a = a->ai_next) {
    fd = ::socket(a->ai_family, a->ai_socktype | SOCK_CLOEXEC, a->ai_protocol);
    if (fd < 0) continue;
    if (::connect(fd, a->ai_addr, a->ai_addrlen) == 0) break;
    ::close(fd);
    fd = -1;
  }
  freeaddrinfo(found);
  if (fd >= 0) {
    const int one = 1;
    setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  }
  return fd;
}

// Set by Ctrl-C in the remote REPL (its SIGINT handler); the connection then sends (abort) for the request it waits on.
volatile std::sig_atomic_t g_interrupted = 0;
void on_sigint(int) { g_interrupted = 1; }
constexpr const char* kAbortTag = "(tag armmon-ctrl-c ";

class Connection {
 public:
  explicit Connection(int fd) : fd_(fd) {}
  ~Connection() { ::close(fd_); }
  bool send(const std::string& text) {
    std::size_t done = 0;
    while (done < text.size()) {
      const ssize_t n = ::send(fd_, text.data() + done, text.size() - done, MSG_NOSIGNAL);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) return false;
      done += static_cast<std::size_t>(n);
    }
    return true;
  }
  bool line(std::string& out) {
    for (;;) {
      const auto nl = buffer_.find('\n');
      if (nl != std::string::npos) {
        out = buffer_.substr(0, nl);
        buffer_.erase(0, nl + 1);
        return true;
      }
      char chunk[65536];
      const ssize_t n = ::recv(fd_, chunk, sizeof chunk, 0);
      if (n < 0 && errno == EINTR) {
        if (g_interrupted) {
          // Ctrl-C while waiting: stop the motion on the server (an emergency stop), keep the session.
          g_interrupted = 0;
          if (!send(std::string(kAbortTag) + "(abort))\n")) return false;
        }
        continue;
      }
      if (n <= 0) return false;
      buffer_.append(chunk, static_cast<std::size_t>(n));
    }
  }
  /// Sends one request and prints every line up to its reply; false when the connection ended.
  /// Sends datum and prints the reply (and any events before it); with as_text an (ok "STRING") reply prints as
  /// the string's text (help, apropos).
  bool request(const std::string& datum, bool& ok, bool as_text = false, std::string (*shown)(const std::string&) = nullptr,
               std::string* last = nullptr) {
    if (!send(datum + "\n")) return false;
    std::string reply;
    for (;;) {
      if (!line(reply)) return false;
      if (reply.rfind(kAbortTag, 0) == 0) {
        std::fputs(";; Ctrl-C: the server was asked to stop the motion\n", stdout);
        continue;
      }
      if (as_text && reply.rfind("(ok \"", 0) == 0 && reply.size() >= 7 && reply.compare(reply.size() - 2, 2, "\")") == 0) {
        std::printf("%s\n", unescape(reply.substr(5, reply.size() - 7)).c_str());
      } else if (last == nullptr) {
        std::printf("%s\n", (shown ? shown(reply) : reply).c_str());
      }
      std::fflush(stdout);
      if (reply.rfind("(event ", 0) != 0) break;
    }
    if (last) *last = reply;
    const bool tagged_ok = reply.rfind("(tag ", 0) == 0 && reply.find(" (ok") != std::string::npos;
    ok = reply.rfind("(ok", 0) == 0 || tagged_ok;
    return true;
  }

 private:
  // The text of a string as Guile writes it: \n \t \" \\ and \xHH; escapes.
  static std::string unescape(const std::string& s) {
    std::string out;
    for (std::size_t i = 0; i < s.size(); ++i) {
      if (s[i] != '\\' || i + 1 >= s.size()) {
        out += s[i];
        continue;
      }
      const char c = s[++i];
      if (c == 'n') out += '\n';
      else if (c == 't') out += '\t';
      else if (c == 'x') {
        const auto end = s.find(';', i);
        if (end == std::string::npos) break;
        out += static_cast<char>(std::strtol(s.substr(i + 1, end - i - 1).c_str(), nullptr, 16));
        i = end;
      } else out += c;
    }
    return out;
  }

  int fd_;
  std::string buffer_;
};

std::unique_ptr<Connection> open_connection(const Endpoint& e) {
  const int fd = connect_to(e);
  if (fd < 0) {
    std::fprintf(stderr, "armmon: cannot connect to %s: %s\n", e.name().c_str(), std::strerror(errno));
    return nullptr;
  }
  auto c = std::make_unique<Connection>(fd);
  std::string token_file = e.token_file;
  if (token_file.empty() && std::getenv("ARMMON_TOKEN_FILE")) token_file = std::getenv("ARMMON_TOKEN_FILE");
  if (!token_file.empty()) {
    bool ok = false;
    std::string token;
    try {
      token = read_token(token_file);
    } catch (const ArgError& error) {
      std::fprintf(stderr, "armmon: %s\n", error.message.c_str());
      return nullptr;
    }
    if (!c->request("(auth " + protocol::quote_string(token) + ")", ok) || !ok) return nullptr;
  }
  return c;
}

// Feeds text to the framer and sends each complete request; false on a framing error or a lost connection.
bool send_complete(protocol::SexpFramer& framer, Connection& c, bool& all_ok, bool& lost,
                   std::string (*shown)(const std::string&) = nullptr) {
  for (;;) {
    protocol::FrameResult r = framer.next();
    if (r.status == protocol::FrameStatus::incomplete) return true;
    if (r.status == protocol::FrameStatus::bad) {
      std::fprintf(stderr, "armmon: %s: %s\n", r.error_key.c_str(), r.message.c_str());
      all_ok = false;
      return false;
    }
    bool ok = false;
    if (!c.request(r.datum, ok, false, shown)) {
      std::fputs("armmon: the server closed the connection\n", stderr);
      lost = true;
      return false;
    }
    all_ok = all_ok && ok;
  }
}

// A framer that recovers from a malformed request: after a framing error (reported once) the rest of that line is
// dropped and framing starts afresh on the next one, so every complete request after a malformed one is still
// sent, and answered, once.
class ResyncingFramer {
 public:
  ResyncingFramer() : framer_(std::make_unique<protocol::SexpFramer>()) {}
  void feed(std::string_view bytes) {
    fed_.append(bytes);
    framer_->feed(bytes);
  }
  // Sends each complete request; false when the connection was lost.
  bool send_complete(Connection& c, bool& all_ok, bool& lost) {
    for (;;) {
      protocol::FrameResult r = framer_->next();
      if (r.status == protocol::FrameStatus::incomplete) return true;
      if (r.status == protocol::FrameStatus::bad) {
        std::fprintf(stderr, "armmon: %s: %s\n", r.error_key.c_str(), r.message.c_str());
        all_ok = false;
        restart_after_line(r.offset);
        continue;
      }
      // What comes before this datum is framed for good: keep only from its start (a later error's offset).
      const auto framed = static_cast<std::size_t>(
          std::min<std::uint64_t>(r.offset > base_ ? r.offset - base_ : 0, fed_.size()));
      fed_.erase(0, framed);
      base_ += framed;
      bool ok = false;
      if (!c.request(r.datum, ok)) {
        std::fputs("armmon: the server closed the connection\n", stderr);
        lost = true;
        return false;
      }
      all_ok = all_ok && ok;
    }
  }

  /// Bytes of an incomplete request not yet sent.
  std::size_t buffered() const { return framer_->buffered(); }

 private:
  void restart_after_line(std::uint64_t offset) {
    const std::size_t at = offset > base_ ? static_cast<std::size_t>(offset - base_) : 0;
    const std::size_t newline = fed_.find('\n', std::min(at, fed_.size()));
    std::string rest = newline == std::string::npos ? std::string() : fed_.substr(newline + 1);
    fed_.clear();
    base_ = 0;
    framer_ = std::make_unique<protocol::SexpFramer>();
    feed(rest);
  }

  std::unique_ptr<protocol::SexpFramer> framer_;
  std::string fed_;         // the bytes fed to framer_ from stream offset base_ on
  std::uint64_t base_ = 0;  // framer_'s stream offset of fed_[0]
};

}  // namespace

int run_client(const std::vector<std::string>& args) {
  Endpoint e;
  std::vector<std::string> expressions;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto value = [&]() -> const std::string& {
      if (i + 1 >= args.size()) {
        std::exit(usage_error("client", a + ": missing value"));
      }
      return args[++i];
    };
    if (a == "--host") {
      e.host = value();
    } else if (a == "--port") {
      e.port = value();
    } else if (a == "--token-file") {
      e.token_file = value();
    } else if (a == "--unix") {
      e.unix_path = value();
    } else if (a.rfind("--", 0) == 0) {
      return usage_error("client", "unknown option " + a + did_you_mean(a, {"--host", "--port", "--unix", "--token-file"}));
    } else {
      expressions.push_back(a);
    }
  }
  auto c = open_connection(e);
  if (!c) return 2;
  ResyncingFramer framer;
  bool all_ok = true, lost = false;
  if (!expressions.empty()) {
    for (const auto& text : expressions) {
      framer.feed(text);
      framer.feed("\n");
      if (!framer.send_complete(*c, all_ok, lost)) break;
    }
  } else {
    char chunk[65536];
    for (;;) {
      const ssize_t n = ::read(0, chunk, sizeof chunk);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) break;
      framer.feed(std::string_view(chunk, static_cast<std::size_t>(n)));
      if (!framer.send_complete(*c, all_ok, lost)) break;
    }
    framer.feed("\n");
    if (!lost) framer.send_complete(*c, all_ok, lost);
    if (!lost && framer.buffered() > 0) {
      std::fputs("armmon: the input ended inside a request; it was not sent\n", stderr);
      all_ok = false;
    }
  }
  if (lost) return 2;
  return all_ok ? 0 : 1;
}

namespace {

// The local REPL's meta-commands a remote one answers through the server: ",d NAME" and ",describe NAME" are
// (help NAME), ",a TEXT" and ",apropos TEXT" (apropos "TEXT"). "" for any other line.
std::string meta_command_request(const std::string& line) {
  std::istringstream words(line);
  std::string command, argument;
  if (!(words >> command) || command.empty() || command[0] != ',') return "";
  std::getline(words, argument);
  const auto first = argument.find_first_not_of(" \t");
  argument = first == std::string::npos ? "" : argument.substr(first, argument.find_last_not_of(" \t") - first + 1);
  if ((command == ",d" || command == ",describe") && !argument.empty()) return "(help " + argument + ")";
  if ((command == ",a" || command == ",apropos") && !argument.empty()) {
    return "(apropos " + protocol::quote_string(argument) + ")";
  }
  return "";
}

// How Guile prints an inexact real: the shortest digits that read back as X, in fixed notation unless the exponent
// form is shorter (or the magnitude is below 1e-3), always with a decimal point ("1.0e7", "0.5", "1.5e-4").
std::string guile_real(double x) {
  char digits[64];
  for (int precision = 1; precision <= 17; ++precision) {
    std::snprintf(digits, sizeof digits, "%.*e", precision - 1, x);
    if (std::strtod(digits, nullptr) == x) break;
  }
  // digits: [-]D[.DDD]e[+-]NN
  std::string text(digits);
  const bool negative = text[0] == '-';
  if (negative) text.erase(0, 1);
  const auto e = text.find('e');
  const int exponent = std::atoi(text.c_str() + e + 1);
  std::string mantissa = text.substr(0, e);
  mantissa.erase(std::remove(mantissa.begin(), mantissa.end(), '.'), mantissa.end());  // the significant digits
  const std::string exp_form =
      mantissa.substr(0, 1) + "." + (mantissa.size() > 1 ? mantissa.substr(1) : "0") + "e" + std::to_string(exponent);
  std::string fixed;
  if (exponent < 0) {
    fixed = "0." + std::string(static_cast<std::size_t>(-exponent - 1), '0') + mantissa;
  } else if (static_cast<std::size_t>(exponent) + 1 >= mantissa.size()) {
    fixed = mantissa + std::string(static_cast<std::size_t>(exponent) + 1 - mantissa.size(), '0') + ".0";
  } else {
    fixed = mantissa.substr(0, static_cast<std::size_t>(exponent) + 1) + "." +
            mantissa.substr(static_cast<std::size_t>(exponent) + 1);
  }
  const bool use_exp = exponent < -3 || (exponent > 0 && exp_form.size() < fixed.size());
  return (negative ? "-" : "") + (use_exp ? exp_form : fixed);
}

// A token that reads as an inexact real in decimal: [+-]digits[.digits][e[+-]digits] with a point or an exponent.
bool inexact_token(const std::string& t) {
  std::size_t i = 0;
  if (i < t.size() && (t[i] == '+' || t[i] == '-')) ++i;
  std::size_t digits = 0;
  bool point = false, exponent = false;
  for (; i < t.size() && (std::isdigit(static_cast<unsigned char>(t[i])) || t[i] == '.'); ++i) {
    if (t[i] == '.') {
      if (point) return false;
      point = true;
    } else {
      ++digits;
    }
  }
  if (digits == 0) return false;
  if (i < t.size() && (t[i] == 'e' || t[i] == 'E')) {
    exponent = true;
    ++i;
    if (i < t.size() && (t[i] == '+' || t[i] == '-')) ++i;
    const std::size_t start = i;
    while (i < t.size() && std::isdigit(static_cast<unsigned char>(t[i]))) ++i;
    if (i == start) return false;
  }
  return i == t.size() && (point || exponent);
}

}  // namespace

// The remote REPL's printing, as the local REPL's (scheme/armmon/shell.scm, for-display): every inexact real of a
// reply (outside strings) rounded to 4 decimals, magnitudes below half the last decimal as 0.0; the server's reply
// itself keeps full precision.
std::string round_reply_for_display(const std::string& reply, int decimals) {
  if (decimals < 0) return reply;
  std::string out;
  std::size_t i = 0;
  auto delimiter = [](char c) { return std::isspace(static_cast<unsigned char>(c)) || c == '(' || c == ')' || c == '"' || c == ';'; };
  while (i < reply.size()) {
    const char c = reply[i];
    if (c == '"') {  // a string: copied as it is
      std::size_t j = i + 1;
      while (j < reply.size() && reply[j] != '"') j += reply[j] == '\\' ? 2 : 1;
      j = std::min(j + 1, reply.size());
      out.append(reply, i, j - i);
      i = j;
    } else if (delimiter(c)) {
      out += c;
      ++i;
    } else {
      std::size_t j = i;
      while (j < reply.size() && !delimiter(reply[j])) ++j;
      std::string token = reply.substr(i, j - i);
      if (inexact_token(token)) {
        const double x = std::strtod(token.c_str(), nullptr);
        if (std::isfinite(x) && std::fabs(x) <= 1e15) {
          const double scale = std::pow(10.0, decimals);
          double r = std::nearbyint(x * scale) / scale;  // halves to even, as Guile's round
          if (r == 0.0) r = 0.0;  // -0.0 prints as 0.0, as the local REPL's (if (zero? r) 0.0 r)
          token = guile_real(r);
        }
      }
      out += token;
      i = j;
    }
  }
  return out;
}

std::string remote_repl_decimals(const std::string& line, int& decimals) {
  static const std::regex form(R"(^\s*\(\s*repl-decimals(\s+([^\s()]+))?\s*\)\s*$)");
  std::smatch m;
  if (!std::regex_match(line, m, form)) return "";
  const auto shown = [](int n) { return n < 0 ? std::string("#f") : std::to_string(n); };
  const std::string before = "(ok " + shown(decimals) + ")";
  if (!m[2].matched) return before;
  const std::string arg = m[2].str();
  if (arg == "#f") {
    decimals = -1;
    return before;
  }
  if (arg.size() <= 2 && std::all_of(arg.begin(), arg.end(), [](char c) { return std::isdigit(static_cast<unsigned char>(c)); }) &&
      std::stoi(arg) <= 17) {
    decimals = std::stoi(arg);
    return before;
  }
  return "(error wrong-type-arg " +
         protocol::quote_string("repl-decimals: argument 1: expected #f or an integer 0..17, got " + arg) + ")";
}

namespace {

// The remote REPL's printing setting, (repl-decimals N): 4 as the local REPL's, -1 for full precision.
int g_display_decimals = 4;

std::string shown_in_remote_repl(const std::string& reply) { return round_reply_for_display(reply, g_display_decimals); }

// Completion in the remote REPL: the names bound in the server's sandbox (asked once per session with
// (sandbox-names)) and the names this session defined.
std::vector<std::string> g_completions;

void add_completion(const std::string& name) {
  const auto at = std::lower_bound(g_completions.begin(), g_completions.end(), name);
  if (at == g_completions.end() || *at != name) g_completions.insert(at, name);
}

// (ok (a b c ...)) -> a b c ...
void load_completions(const std::string& reply) {
  const auto open = reply.find("(ok (");
  if (open != 0) return;
  std::istringstream names(reply.substr(5, reply.size() >= 7 ? reply.size() - 7 : 0));
  std::string name;
  while (names >> name) {
    if (name.size() >= 2 && name.front() == '"' && name.back() == '"') name = name.substr(1, name.size() - 2);
    add_completion(name);
  }
}

// (define NAME ... or (define (NAME ... in a line the user sent: NAME completes from then on.
void note_definitions(const std::string& line) {
  for (std::size_t at = line.find("(define"); at != std::string::npos; at = line.find("(define", at + 1)) {
    std::size_t i = line.find_first_of(" \t", at);
    if (i == std::string::npos) return;
    i = line.find_first_not_of(" \t(", i);
    if (i == std::string::npos) return;
    const std::size_t end = line.find_first_of(" \t()", i);
    add_completion(line.substr(i, end == std::string::npos ? std::string::npos : end - i));
  }
}

char* completion_generator(const char* text, int state) {
  static std::size_t next = 0;
  static std::string prefix;
  if (state == 0) {
    prefix = text;
    next = static_cast<std::size_t>(
        std::lower_bound(g_completions.begin(), g_completions.end(), prefix) - g_completions.begin());
  }
  if (next < g_completions.size() && g_completions[next].rfind(prefix, 0) == 0) {
    return strdup(g_completions[next++].c_str());
  }
  return nullptr;
}

char** complete_name(const char* text, int, int) {
  rl_attempted_completion_over = 1;  // no file-name completion
  return rl_completion_matches(text, completion_generator);
}

std::string remote_history_file() {
  const char* home = std::getenv("HOME");
  return std::string(home ? home : ".") + "/.armmon_remote_history";
}

// One line from the terminal through libedit (editing, history); false at Ctrl-D. Ctrl-C sets interrupted.
bool edited_line(const char* prompt, std::string& line, bool& interrupted) {
  interrupted = false;
  char* text = readline(prompt);
  if (!text) {
    if (g_interrupted) {
      g_interrupted = 0;
      line.clear();
      interrupted = true;
      return true;
    }
    return false;
  }
  line = text;
  std::free(text);
  if (line.find_first_not_of(" \t") != std::string::npos) add_history(line.c_str());
  return true;
}

}  // namespace

int run_remote_repl(const std::string& host_port) {
  Endpoint e;
  const auto colon = host_port.rfind(':');
  if (host_port.find('/') != std::string::npos) {
    e.unix_path = host_port;  // a path: the daemon's Unix socket
  } else if (colon == std::string::npos || colon == 0 || colon + 1 == host_port.size()) {
    std::fputs("armmon: repl --connect HOST:PORT|PATH\n", stderr);
    return 2;
  } else {
    e.host = host_port.substr(0, colon);
    if (e.host.size() > 2 && e.host.front() == '[' && e.host.back() == ']') e.host = e.host.substr(1, e.host.size() - 2);
    e.port = host_port.substr(colon + 1);
  }
  auto c = open_connection(e);
  if (!c) return 2;
  const bool tty = isatty(0);
  if (tty) std::printf(";; armmon: connected to %s. Requests are evaluated in the server's sandbox; Ctrl-C stops a "
                       "motion; ,q or Ctrl-D leaves.\n", host_port.c_str());
  struct sigaction action {};
  action.sa_handler = on_sigint;
  sigemptyset(&action.sa_mask);
  action.sa_flags = 0;  // no SA_RESTART: a blocked read returns EINTR
  sigaction(SIGINT, &action, nullptr);
  if (tty) {
    // Completion from the server's bindings, asked once; history in its own file.
    bool ok = false;
    std::string names;
    if (!c->request("(sandbox-names)", ok, false, nullptr, &names)) return 2;
    if (ok) load_completions(names);
    rl_readline_name = "armmon-remote";
    rl_basic_word_break_characters = const_cast<char*>(" \t\n\"'`()#;");
    rl_attempted_completion_function = complete_name;
    using_history();
    read_history(remote_history_file().c_str());
  }
  auto framer = std::make_unique<protocol::SexpFramer>();
  std::string line;
  for (;;) {
    if (tty) {
      bool interrupted = false;
      if (!edited_line(framer->buffered() ? "... " : "armmon> ", line, interrupted)) break;
      if (interrupted) {  // Ctrl-C at the prompt: drop the request being typed
        framer = std::make_unique<protocol::SexpFramer>();
        std::puts("");
        continue;
      }
      note_definitions(line);
    } else if (!std::getline(std::cin, line)) {
      if (!g_interrupted || std::cin.eof()) break;
      // Ctrl-C at the prompt: drop the line being typed, prompt again.
      g_interrupted = 0;
      std::cin.clear();
      framer = std::make_unique<protocol::SexpFramer>();
      if (tty) std::puts("");
      continue;
    }
    if (!framer->buffered()) {
      if (line == ",q" || line == ",quit") break;
      const std::string meta = meta_command_request(line);
      if (!meta.empty()) {
        bool ok = false;
        if (!c->request(meta, ok, true)) {
          if (tty) write_history(remote_history_file().c_str());
          return 2;
        }
        continue;
      }
    }
    if (!framer->buffered()) {
      const std::string answer = remote_repl_decimals(line, g_display_decimals);
      if (!answer.empty()) {
        std::puts(answer.c_str());
        continue;
      }
    }
    framer->feed(line);
    framer->feed("\n");
    bool all_ok = true, lost = false;
    if (!send_complete(*framer, *c, all_ok, lost, shown_in_remote_repl)) {
      if (lost) {
        if (tty) write_history(remote_history_file().c_str());
        return 2;
      }
      framer = std::make_unique<protocol::SexpFramer>();  // a framing error: start afresh
    }
  }
  if (tty) {
    write_history(remote_history_file().c_str());
    std::puts("");
  }
  return 0;
}

}  // namespace armmon::daemon
