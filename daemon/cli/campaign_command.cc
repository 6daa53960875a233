// SPDX-License-Identifier: Apache-2.0
// `armmon campaign`: see campaign_command.h. Every refusal is one line on stderr and exit status 2.
#include "daemon/cli/campaign_command.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "daemon/cli/campaign_format.h"

namespace armmon::daemon {
namespace {

using campaign::CampaignError;
using campaign::CampaignFile;
using campaign::Json;

const char* kCampaignUsage =
    "usage: armmon campaign merge FILE... [-o OUT] [--json SUMMARY]\n"
    "       armmon campaign summary FILE [--json SUMMARY]\n"
    "       armmon campaign compare A B\n"
    "       armmon campaign rerun FILE [--results OUT]\n"
    "  merge joins the per-trial files of shards 1..N of one campaign (armmon insert --shard K/N --results FILE)\n"
    "  into the file one unsharded run writes, the same bytes apart from the host and the runs' wall_s; it refuses\n"
    "  files of different campaigns or builds, duplicated, missing or incomplete shards (exit 2, one line). It\n"
    "  writes OUT (default standard output) and, given -o, prints the campaign's summary line.\n"
    "  summary prints a campaign file's summary line (as armmon insert does) and can write the --json summary.\n"
    "  compare exits 0 when two campaign files hold the same result apart from host and wall_s, else 1 and the\n"
    "  first line that differs.\n"
    "  rerun prints the armmon insert command that re-runs the campaign (or the shard) a file holds, every setting\n"
    "  of its header spelled out; with --results, the command writes its per-trial file to OUT.";

struct Refused {
  std::string message;
};

std::vector<Json> trial_values(const CampaignFile& f) {
  std::vector<Json> out;
  for (const auto& line : f.lines) out.push_back(Json::parse(line));
  return out;
}

void write_file(const std::string& path, const std::string& text, const char* what) {
  FILE* f = std::fopen(path.c_str(), "w");
  if (!f) throw Refused{std::string(what) + ": cannot write " + path + ": " + std::strerror(errno)};
  const bool ok = std::fwrite(text.data(), 1, text.size(), f) == text.size();
  if (std::fclose(f) != 0 || !ok) throw Refused{std::string(what) + ": cannot write " + path};
}

void write_summary(const CampaignFile& f, const std::string& json, bool print) {
  const auto trials = trial_values(f);
  const auto s = campaign::summarise(f.header, trials);
  if (print) std::printf("%s\n", campaign::summary_line(f.header, s).c_str());
  if (!json.empty()) write_file(json, campaign::summary_json(f.header, trials, s), "--json");
}

int merge(const std::vector<std::string>& args) {
  std::vector<std::string> files;
  std::string out, json;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "-o" || a == "--output" || a == "--json") {
      if (i + 1 >= args.size()) throw Refused{a + ": missing value"};
      (a == "--json" ? json : out) = args[++i];
    } else if (a.size() > 1 && a[0] == '-') {
      throw Refused{"campaign merge: unknown option " + a};
    } else {
      files.push_back(a);
    }
  }
  if (files.empty()) throw Refused{"campaign merge: which files? (armmon campaign merge SHARD.jsonl... -o OUT)"};
  std::vector<CampaignFile> shards;
  for (const auto& path : files) shards.push_back(campaign::read_campaign(path));
  const std::string merged = campaign::merge(shards);
  if (out.empty()) {
    std::fwrite(merged.data(), 1, merged.size(), stdout);
  } else {
    write_file(out, merged, "-o");
  }
  if (!out.empty() || !json.empty()) {
    write_summary(campaign::parse_campaign(out.empty() ? "merged" : out, merged), json, !out.empty());
  }
  return 0;
}

int summary(const std::vector<std::string>& args) {
  std::string file, json;
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--json") {
      if (i + 1 >= args.size()) throw Refused{"--json: missing value"};
      json = args[++i];
    } else if (file.empty() && (args[i].empty() || args[i][0] != '-')) {
      file = args[i];
    } else {
      throw Refused{"campaign summary: unexpected argument " + args[i]};
    }
  }
  if (file.empty()) throw Refused{"campaign summary: which file?"};
  write_summary(campaign::read_campaign(file), json, true);
  return 0;
}

int compare(const std::vector<std::string>& args) {
  if (args.size() != 2) throw Refused{"campaign compare: give two files"};
  const std::string a = campaign::comparable(campaign::read_campaign(args[0]));
  const std::string b = campaign::comparable(campaign::read_campaign(args[1]));
  if (a == b) {
    std::printf("same: %s and %s hold the same campaign result (apart from host and wall_s)\n", args[0].c_str(),
                args[1].c_str());
    return 0;
  }
  std::size_t line = 1, i = 0;
  while (i < a.size() && i < b.size() && a[i] == b[i]) {
    if (a[i] == '\n') ++line;
    ++i;
  }
  std::printf("differ: %s and %s first differ at line %zu\n", args[0].c_str(), args[1].c_str(), line);
  return 1;
}

int rerun(const std::vector<std::string>& args) {
  std::string file, results;
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--results") {
      if (i + 1 >= args.size()) throw Refused{"--results: missing value"};
      results = args[++i];
    } else if (file.empty() && (args[i].empty() || args[i][0] != '-')) {
      file = args[i];
    } else {
      throw Refused{"campaign rerun: unexpected argument " + args[i]};
    }
  }
  if (file.empty()) throw Refused{"campaign rerun: which file?"};
  const CampaignFile f = campaign::read_campaign(file);
  std::printf("%s\n", campaign::rerun_command(f.header, f.shard, results).c_str());
  return 0;
}

}  // namespace

int run_campaign(const std::vector<std::string>& args) {
  if (args.empty()) {
    std::fprintf(stderr, "%s\n", kCampaignUsage);
    return 2;
  }
  if (args[0] == "--help" || args[0] == "-h") {
    std::puts(kCampaignUsage);
    return 0;
  }
  const std::string sub = args[0];
  const std::vector<std::string> rest(args.begin() + 1, args.end());
  for (const auto& a : rest) {
    if (a == "--help" || a == "-h") {
      std::puts(kCampaignUsage);
      return 0;
    }
  }
  try {
    if (sub == "merge") return merge(rest);
    if (sub == "summary") return summary(rest);
    if (sub == "compare") return compare(rest);
    if (sub == "rerun") return rerun(rest);
    throw Refused{"campaign: unknown command '" + sub + "' (merge, summary, compare or rerun)"};
  } catch (const Refused& r) {
    std::fprintf(stderr, "armmon: %s\n", r.message.c_str());
  } catch (const CampaignError& e) {
    std::fprintf(stderr, "armmon: %s\n", e.what());
  }
  return 2;
}

}  // namespace armmon::daemon
