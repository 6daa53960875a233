#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""Summarises bayonet campaign files (tools/bayonet_campaign.sh): per file, trials, locked by the truth, self-judged
locked, agreement (false successes: judged locked and not; false alarms: the reverse), failures by stage and reason,
and the simulated time's median and worst.

    python3 tools/bayonet_summary.py docs/data/bayonet/*.txt
"""
import statistics
import sys


def parse(path):
    trials = []
    for line in open(path):
        if line.startswith("#") or not line.strip():
            continue
        fields = dict(item.split("=", 1) for item in line.split() if "=" in item)
        trials.append(fields)
    return trials


def main(paths):
    for path in paths:
        trials = parse(path)
        ran = [t for t in trials if "outcome" in t]
        locked = [t for t in ran if t["outcome"] == "locked"]
        judged = [t for t in ran if t.get("self_judged") == "locked"]
        both = [t for t in ran if t["outcome"] == "locked" and t.get("self_judged") == "locked"]
        false_success = [t for t in ran if t.get("self_judged") == "locked" and t["outcome"] != "locked"]
        false_alarm = [t for t in ran if t.get("self_judged") != "locked" and t["outcome"] == "locked"]
        times = [float(t["time_s"]) for t in ran if t.get("time_s", "-") != "-"]
        print(f"{path}: {len(trials)} trials, {len(trials) - len(ran)} did not run; locked (truth) {len(locked)}, "
              f"self-judged locked {len(judged)}, both {len(both)}; false successes {len(false_success)}, "
              f"false alarms {len(false_alarm)}")
        if times:
            print(f"  simulated time: median {statistics.median(times):.1f} s, worst {max(times):.1f} s")
        skipped = sum(1 for t in ran if "find-entry" not in t.get("stages", ""))
        print(f"  no entry search (the pins landed at an entry: in it, or on its edge): {skipped}")
        for t in ran:
            if not (t["outcome"] == "locked" and t.get("self_judged") == "locked"):
                print(f"  seed {t['seed']}: outcome={t['outcome']} self_judged={t.get('self_judged')} "
                      f"failed_stage={t.get('failed_stage')} reason={t.get('reason')} stages={t.get('stages')}")
        for t in trials:
            if "outcome" not in t:
                print(f"  seed {t['seed']}: did not run: {' '.join(k for k in t if k != 'seed')}")


if __name__ == "__main__":
    main(sys.argv[1:])
