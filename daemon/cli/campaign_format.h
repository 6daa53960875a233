// SPDX-License-Identifier: Apache-2.0
// The per-trial campaign file (docs/campaigns.md): JSON Lines, a header line naming the format, the campaign's
// parameters, the commit, the armmon version, the shard and the host, then one line per trial in trial order.
// `armmon insert --results` writes it, `armmon campaign merge` joins shards of one campaign into the file an
// unsharded run writes (byte for byte, apart from the host and the runs' wall_s).
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace armmon::daemon::campaign {

inline constexpr const char* kFormat = "armmon-campaign";
inline constexpr int kVersion = 2;  // 2: the drawn world (block, vision, perturbation, clocks); 1 still reads

/// A bad file or a refused merge: one line, naming the file.
struct CampaignError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// A small JSON value. Numbers keep their text, so a line read and written again is the same bytes; objects keep
/// their members' order.
struct Json {
  enum class Type { null, boolean, number, string, array, object };
  Type type = Type::null;
  bool boolean = false;
  std::string text;  // a number's text or a string's value
  std::vector<Json> items;
  std::vector<std::pair<std::string, Json>> members;

  static Json null_value() { return {}; }
  static Json of(bool b);
  static Json of(const std::string& s);
  static Json of(const char* s) { return of(std::string(s)); }
  static Json number(const std::string& text);  // text must be a JSON number
  static Json number(std::int64_t v);
  static Json number(std::uint64_t v);
  static Json number(double v);  // shortest text that reads back the same; null when not finite
  static Json array();
  static Json object();

  /// Throws CampaignError on anything but one complete JSON value.
  static Json parse(const std::string& text);
  std::string dump() const;  // compact: {"a":1,"b":[true,null]}

  Json& set(const std::string& key, Json value);  // replaces or appends
  Json& push(Json value);
  const Json* find(const std::string& key) const;
  void erase(const std::string& key);
  bool is_null() const { return type == Type::null; }
  double as_number() const;  // NaN unless a number
  std::string as_string() const { return type == Type::string ? text : std::string(); }
  bool operator==(const Json& o) const { return dump() == o.dump(); }
};

/// The commit armmon was built from (git rev-parse HEAD at build time, "-dirty" if tracked files had changed),
/// or "unknown"; the armmon version; this host's name.
std::string build_commit();
std::string armmon_version();
std::string host_name();

/// Shard K of N holds the trials k with k mod N == K - 1 (round-robin).
struct Shard {
  int k = 1, n = 1;
  bool contains(int trial) const { return trial % n == k - 1; }
  int size(int trials) const { return trials >= k ? (trials - k) / n + 1 : 0; }
  std::string text() const { return std::to_string(k) + "/" + std::to_string(n); }
};
/// Parses "K/N" (1 <= K <= N <= 100000); throws std::invalid_argument with a one-line reason.
Shard parse_shard(const std::string& text);

/// One campaign file read back.
struct CampaignFile {
  std::string path;
  Json header;
  std::vector<std::string> lines;  // the trial lines as written
  std::vector<int> indices;        // each line's trial index
  Shard shard;                     // {1,1} for an unsharded or merged file
  bool sharded = false;
  int trials = 0;                  // the campaign's trial count
};
/// Throws CampaignError (naming the file and line) when it is not a campaign file of this version.
CampaignFile read_campaign(const std::string& path);
CampaignFile parse_campaign(const std::string& path, const std::string& contents);

/// Joins shards 1..N of one campaign into its unsharded file's text. Throws CampaignError, one line, when the
/// files belong to different campaigns, a shard is duplicated, missing or incomplete.
std::string merge(const std::vector<CampaignFile>& shards);

/// The file's text with the fields that may differ between hosts and runs (host, each run's wall_s) removed, to
/// compare two campaign results.
std::string comparable(const CampaignFile& file);

/// The `armmon insert` command line that re-runs shard `shard` of the campaign in `header`.
std::string rerun_command(const Json& header, const Shard& shard, const std::string& results);

/// A campaign's counts: the summary line of `armmon insert` and its --json file.
struct Summary {
  std::size_t trials = 0, inserted = 0;
  std::vector<std::string> timings;
  std::vector<std::size_t> per_timing;
  std::vector<double> times, peaks;  // the first timing's runs that ran
  // Over every run that judged itself (issue #13, point 7): self-judged inserted; a false success is self-judged
  // inserted while the truth is not seated (must be 0), a false alarm self-judged failed while it is seated.
  std::size_t judged_runs = 0, self_inserted = 0, false_successes = 0, false_alarms = 0;
  std::size_t searches = 0, searches_found = 0, retries = 0;  // the recovery's, over the same runs
};
Summary summarise(const Json& header, const std::vector<Json>& trials);
/// The outcome a campaign counts (a run's `outcome` and `self_judged`): `locked` when its header names a bayonet,
/// `seated` when it names a thread, else `inserted`.
std::string goal(const Json& header);
/// `PEG: inserted K/N (paper K/N, ideal K/N)  time median ... (paper timing; clearance ..., seed S[, shard K/N])`,
/// then, when the runs judged themselves, `  self-judged inserted K/R runs, false successes F, false alarms A,
/// searches S (found K), retries R`. A bayonet campaign: `round with bayonet SPEC: locked K/N ...`, `self-judged
/// locked K/R runs ...`; a thread campaign: `round with thread SPEC: seated K/N ...`.
std::string summary_line(const Json& header, const Summary& s);
/// The --json summary (the format tools/campaigns.py has read since before the per-trial file).
std::string summary_json(const Json& header, const std::vector<Json>& trials, const Summary& s);

}  // namespace armmon::daemon::campaign
