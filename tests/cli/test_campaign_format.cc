// SPDX-License-Identifier: Apache-2.0
// The per-trial campaign file and its merge (daemon/cli/campaign_format.h): on synthetic files, no simulation.
#include <catch2/catch.hpp>

#include <string>
#include <vector>

#include "daemon/cli/campaign_format.h"

using namespace armmon::daemon::campaign;

namespace {

std::string header(int k, int n, int trials = 5, int seed = 1, const char* host = "a", const char* commit = "c1") {
  std::string shard = n == 0 ? "null" : "{\"k\":" + std::to_string(k) + ",\"n\":" + std::to_string(n) +
                                            ",\"split\":\"round-robin\"}";
  return std::string("{\"format\":\"armmon-campaign\",\"version\":1,\"campaign\":{\"peg\":\"square\",\"clearance_mm\":null,"
                     "\"vision_error_mm\":6.35,\"vision_error_deg\":5,\"timings\":[\"ideal\"],\"perturb\":\"none\","
                     "\"trials\":") +
         std::to_string(trials) + ",\"seed\":" + std::to_string(seed) + "},\"commit\":\"" + commit +
         "\",\"armmon_version\":\"0.1.0\",\"shard\":" + shard + ",\"host\":\"" + host + "\"}\n";
}

std::string trial(int index, bool inserted = true, double wall = 1.5) {
  return "{\"trial\":" + std::to_string(index) + ",\"seed\":" + std::to_string(1000 + index) +
         ",\"shape\":\"square\",\"clearance_mm\":0.25,\"inserted\":" + (inserted ? "true" : "false") +
         ",\"runs\":[{\"timing\":\"ideal\",\"ran\":true,\"outcome\":\"" + (inserted ? "inserted" : "failed") +
         "\",\"inserted\":" + (inserted ? "true" : "false") + ",\"time_s\":" + std::to_string(10 + index) +
         ".5,\"peak_force_N\":2" + std::to_string(index) + ".25,\"stages\":[],\"error\":null,\"wall_s\":" +
         std::to_string(wall) + "}]}\n";
}

// Shard k of n of a 5-trial campaign, its trials in order.
CampaignFile shard_file(int k, int n, int trials = 5, int seed = 1, const char* host = "a") {
  std::string text = header(k, n, trials, seed, host);
  for (int t = 0; t < trials; ++t) {
    if (t % n == k - 1) text += trial(t, t != 3, 1.0 + k);
  }
  return parse_campaign("shard" + std::to_string(k) + ".jsonl", text);
}

std::string refusal(const std::vector<CampaignFile>& files) {
  try {
    merge(files);
  } catch (const CampaignError& e) {
    return e.what();
  }
  return "(merged)";
}

}  // namespace

TEST_CASE("campaign JSON: a line read and written again is the same bytes", "[quick][campaign]") {
  const std::string line = "{\"a\":1.250,\"b\":[true,false,null],\"c\":\"x\\\"y\\\\z\",\"d\":{\"e\":-0.000,\"f\":1e-3}}";
  CHECK(Json::parse(line).dump() == line);
  CHECK(Json::parse(" { \"a\" : [ 1 , 2 ] } ").dump() == "{\"a\":[1,2]}");
  CHECK(Json::number(0.25).dump() == "0.25");
  CHECK(Json::number(6.35).dump() == "6.35");
  CHECK(Json::number(5.0).dump() == "5");
  CHECK(Json::number(std::nan("")).dump() == "null");
  CHECK_THROWS_AS(Json::parse("{\"a\":1"), CampaignError);
  CHECK_THROWS_AS(Json::parse("{\"a\":nan}"), CampaignError);
  CHECK_THROWS_AS(Json::parse("[1] x"), CampaignError);
  CHECK_THROWS_AS(Json::number("1."), CampaignError);
  CHECK_THROWS_AS(Json::parse(std::string(100, '[') + std::string(100, ']')), CampaignError);
}

TEST_CASE("shards: K/N parsed, round-robin membership and sizes", "[quick][campaign]") {
  const Shard s = parse_shard("2/3");
  CHECK(s.k == 2);
  CHECK(s.n == 3);
  CHECK(s.contains(1));
  CHECK(s.contains(4));
  CHECK_FALSE(s.contains(0));
  CHECK(s.size(5) == 2);  // trials 1 and 4
  CHECK(s.size(1) == 0);
  CHECK(Shard{1, 1}.size(7) == 7);
  for (const char* bad : {"0/3", "4/3", "3", "a/b", "1/0", "-1/2", "1/2/3", ""}) {
    CAPTURE(bad);
    CHECK_THROWS_AS(parse_shard(bad), std::invalid_argument);
  }
}

TEST_CASE("merge: shards 1..N in any order give the unsharded file, hosts joined", "[quick][campaign]") {
  std::string whole = header(0, 0, 5, 1, "a");
  for (int t = 0; t < 5; ++t) whole += trial(t, t != 3, 1.0 + (t % 2 + 1));
  const std::string merged = merge({shard_file(2, 2, 5, 1, "b"), shard_file(1, 2, 5, 1, "a")});
  const CampaignFile m = parse_campaign("merged", merged);
  CHECK(m.lines.size() == 5);
  CHECK(m.indices == std::vector<int>{0, 1, 2, 3, 4});
  CHECK(m.header.find("host")->as_string() == "a,b");
  CHECK(m.header.find("shard")->is_null());
  // Apart from the host, the same bytes as one unsharded run.
  CHECK(comparable(m) == comparable(parse_campaign("whole", whole)));
  // A single unsharded file merges to itself (apart from the host list).
  CHECK(merge({parse_campaign("whole", whole)}) == whole);
}

TEST_CASE("compare ignores host and wall_s, nothing else", "[quick][campaign]") {
  const CampaignFile a = parse_campaign("a", header(0, 0, 1, 1, "a") + trial(0, true, 1.0));
  const CampaignFile b = parse_campaign("b", header(0, 0, 1, 1, "b") + trial(0, true, 9.0));
  const CampaignFile c = parse_campaign("c", header(0, 0, 1, 1, "b") + trial(0, false, 1.0));
  CHECK(comparable(a) == comparable(b));
  CHECK(comparable(a) != comparable(c));
}

TEST_CASE("merge refuses, in one line each: other campaigns, builds and splits, duplicates, missing, incomplete",
          "[quick][campaign]") {
  const std::string other_seed = refusal({shard_file(1, 2, 5, 1), shard_file(2, 2, 5, 2)});
  CHECK(other_seed.find("different campaigns (seed 1 vs 2)") != std::string::npos);
  CHECK(other_seed.find('\n') == std::string::npos);

  const CampaignFile other_build = parse_campaign("b.jsonl", header(2, 2, 5, 1, "a", "c2") + trial(1) + trial(3));
  CHECK(refusal({shard_file(1, 2), other_build}).find("different builds") != std::string::npos);

  CHECK(refusal({shard_file(1, 2), shard_file(2, 3)}).find("different splits") != std::string::npos);

  const std::string duplicated = refusal({shard_file(1, 3), shard_file(2, 3), shard_file(2, 3)});
  CHECK(duplicated.find("shard 2/3 given twice") != std::string::npos);

  const std::string missing = refusal({shard_file(2, 4)});
  CHECK(missing.find("missing shards 1/4, 3/4, 4/4 of 4") != std::string::npos);
  CHECK(missing.find("--shard 1/4") != std::string::npos);  // and how to re-run one
  CHECK(missing.find('\n') == std::string::npos);

  // A shard that died after its first trial: the merge says which and how to re-run it alone.
  const CampaignFile cut = parse_campaign("s1.jsonl", header(1, 2) + trial(0));
  const std::string incomplete = refusal({cut, shard_file(2, 2)});
  CHECK(incomplete.find("s1.jsonl (shard 1/2) is incomplete: 1 of 3 trials, first missing 2") != std::string::npos);
  CHECK(incomplete.find("--shard 1/2 --results s1.jsonl") != std::string::npos);

  const CampaignFile wrong = parse_campaign("w.jsonl", header(1, 2) + trial(0) + trial(1) + trial(2));
  CHECK(refusal({wrong, shard_file(2, 2)}).find("trial 1 is not in shard 1/2") != std::string::npos);
}

TEST_CASE("campaign files: what is not one is named, with its line", "[quick][campaign]") {
  auto error = [](const std::string& text) {
    try {
      parse_campaign("f.jsonl", text);
    } catch (const CampaignError& e) {
      return std::string(e.what());
    }
    return std::string("(read)");
  };
  CHECK(error("").find("f.jsonl: empty") != std::string::npos);
  CHECK(error("{\"trial\":0}\n").find("not an armmon campaign file") != std::string::npos);
  CHECK(error(header(1, 1).substr(0, 40) + "\n").find("not an armmon campaign file") != std::string::npos);
  // Version 1 (before the drawn world) still reads; a version this armmon does not know is refused by name.
  CHECK(error(header(1, 1) + trial(0)) == "(read)");
  std::string v3 = header(1, 1);
  v3.replace(v3.find("\"version\":1"), 11, "\"version\":3");
  CHECK(error(v3).find("version 3, this armmon reads versions 1 to 2") != std::string::npos);
  CHECK(error(header(1, 1) + trial(0) + "{\"trial\":1,\"se").find("f.jsonl:3: not a trial record") != std::string::npos);
  CHECK(error(header(1, 1) + trial(7)).find("f.jsonl:2: not a trial record of this campaign") != std::string::npos);
}

TEST_CASE("summary: the counts of the line armmon insert prints", "[quick][campaign]") {
  const CampaignFile f = parse_campaign("m", merge({shard_file(1, 2), shard_file(2, 2)}));
  std::vector<Json> trials;
  for (const auto& line : f.lines) trials.push_back(Json::parse(line));
  const Summary s = summarise(f.header, trials);
  CHECK(s.trials == 5);
  CHECK(s.inserted == 4);
  CHECK(s.per_timing == std::vector<std::size_t>{4});
  const std::string line = summary_line(f.header, s);
  CHECK(line.rfind("square: inserted 4/5 (ideal 4/5)  time median 12.50 s worst 14.50 s  peak force median 22.2 N "
                   "worst 24.2 N  (ideal timing; clearance default, vision error 6.35 mm 5 deg, seed 1)",
                   0) == 0);
  const std::string json = summary_json(f.header, trials, s);
  CHECK(json.find("\"trials\": 5, \"inserted\": 4") != std::string::npos);
  CHECK(json.find("{\"trial\": 3, \"seed\": 1003, \"inserted\": false") != std::string::npos);
}

TEST_CASE("the re-run command names every parameter of the campaign", "[quick][campaign]") {
  const CampaignFile f = shard_file(2, 3);
  // Version 1: the world and the strategy shared one bound, and the arm started over the fixed block.
  CHECK(rerun_command(f.header, f.shard, "out/s 2.jsonl") ==
        "armmon insert --peg square --vision-error 6.35,5 --timing ideal --trials 5 --seed 1 --assumed-error 6.35,5 "
        "--start over-hole --block fixed --shard 2/3 --results 'out/s 2.jsonl'");
  // Version 2: every parameter of the drawn world.
  const Json v2 = Json::parse(
      "{\"format\":\"armmon-campaign\",\"version\":2,\"campaign\":{\"peg\":\"square\",\"clearance_mm\":0.05,"
      "\"vision_error_mm\":12.7,\"vision_error_deg\":10,\"assumed_error_mm\":6.35,\"assumed_error_deg\":5,"
      "\"vision_model\":\"gaussian\",\"start\":\"home\",\"block\":\"drawn\",\"timings\":[\"paper\",\"ideal\"],"
      "\"perturb\":\"nominal\",\"trials\":800,\"seed\":3},\"shard\":null}");
  CHECK(rerun_command(v2, Shard{}, "") ==
        "armmon insert --peg square --clearance 0.05 --vision-error 12.7,10 --timing both --trials 800 --seed 3 "
        "--assumed-error 6.35,5 --vision-model gaussian --perturb nominal --start home --block drawn");
  // A sweep point: the free timing settings laid over the profiles.
  const Json swept = Json::parse(
      "{\"format\":\"armmon-campaign\",\"version\":2,\"campaign\":{\"peg\":\"round\",\"clearance_mm\":null,"
      "\"vision_error_mm\":6.35,\"vision_error_deg\":5,\"assumed_error_mm\":6.35,\"assumed_error_deg\":5,"
      "\"vision_model\":\"uniform\",\"start\":\"home\",\"block\":\"drawn\",\"timings\":[\"modern\"],"
      "\"perturb\":\"none\",\"trials\":4,\"seed\":1,"
      "\"timing_settings\":{\"alter-period_ms\":8,\"sensor-delay_ms\":2.5}},\"shard\":null}");
  CHECK(rerun_command(swept, Shard{}, "") ==
        "armmon insert --peg round --vision-error 6.35,5 --timing modern --trials 4 --seed 1 --assumed-error 6.35,5 "
        "--vision-model uniform --perturb none --start home --block drawn --alter-period 8 --sensor-delay 2.5");
  // A drawn peg (--peg-file): its polygon is the peg, the file re-runs it and names it in the summary.
  const Json drawn = Json::parse(
      "{\"format\":\"armmon-campaign\",\"version\":2,\"campaign\":{\"peg\":\"(polygon (0 0) (40 0) (20 30))\","
      "\"peg_file\":\"parts/tri.svg\",\"clearance_mm\":null,\"vision_error_mm\":6.35,\"vision_error_deg\":5,"
      "\"assumed_error_mm\":6.35,\"assumed_error_deg\":5,\"vision_model\":\"gaussian\",\"start\":\"home\","
      "\"block\":\"drawn\",\"timings\":[\"paper\",\"ideal\"],\"perturb\":\"nominal\",\"trials\":200,\"seed\":1},"
      "\"shard\":null}");
  CHECK(rerun_command(drawn, Shard{}, "") ==
        "armmon insert --peg-file parts/tri.svg --vision-error 6.35,5 --timing both --trials 200 --seed 1 "
        "--assumed-error 6.35,5 --vision-model gaussian --perturb nominal --start home --block drawn");
  CHECK(summary_line(drawn, Summary{}).rfind("parts/tri.svg: inserted 0/0", 0) == 0);
  // The contact backend, named in the header since it was recorded: the re-run asks for the same one.
  const Json exact = Json::parse(
      "{\"format\":\"armmon-campaign\",\"version\":2,\"campaign\":{\"peg\":\"round\",\"clearance_mm\":null,"
      "\"vision_error_mm\":6.35,\"vision_error_deg\":5,\"assumed_error_mm\":6.35,\"assumed_error_deg\":5,"
      "\"vision_model\":\"gaussian\",\"start\":\"home\",\"block\":\"drawn\",\"timings\":[\"paper\",\"ideal\"],"
      "\"contact\":\"exact\",\"perturb\":\"nominal\",\"trials\":8,\"seed\":1},\"shard\":null}");
  CHECK(rerun_command(exact, Shard{}, "") ==
        "armmon insert --peg round --vision-error 6.35,5 --timing both --trials 8 --seed 1 --assumed-error 6.35,5 "
        "--vision-model gaussian --perturb nominal --start home --block drawn --contact exact");
}
