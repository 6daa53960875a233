#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""End-to-end tests of per-trial campaign files, shards, merges and sweeps (docs/campaigns.md).

    campaign_test.py shards ARMMON DIR       shards 1..N merged equal one unsharded run; the summary's counts
    campaign_test.py refusals ARMMON DIR     merge's refusals through the command line (no simulation)
    campaign_test.py options ARMMON DIR      insert's option errors: exit 2, one line
    campaign_test.py sweepfile ARMMON DIR    sweep files (plain and Scheme) expand to campaigns; their errors
    campaign_test.py parallel ARMMON DIR     a small sweep with GNU parallel (--sshlogin :) equals the unsharded run
    campaign_test.py slurm ARMMON DIR        the same sweep as a Slurm job array on a single-node Slurm started here

Prints "ok" last on success; exits 77 (skipped) where a test cannot run (slurm: not root).
"""
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CAMPAIGNS = os.path.join(ROOT, "tools", "campaigns.py")
SKIP = 77
# A tiny campaign: the fast triangle under ideal timing.
CAMPAIGN = ["--peg", "triangle", "--timing", "ideal", "--trials", "3", "--seed", "5"]


def fail(message):
    print(f"FAIL: {message}")
    sys.exit(1)


def run(cmd, expect=None, **kw):
    proc = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **kw)
    if expect is not None and proc.returncode not in (expect if isinstance(expect, tuple) else (expect,)):
        fail(f"{' '.join(cmd)}: exit {proc.returncode}, expected {expect}\n{proc.stdout}\n{proc.stderr}")
    return proc


def stripped(path):
    """A campaign file without its host and wall_s fields: what must be equal whatever ran it."""
    out = []
    with open(path) as f:
        for number, line in enumerate(f):
            value = json.loads(line)
            if number == 0:
                value.pop("host", None)
            else:
                for r in value["runs"]:
                    r.pop("wall_s", None)
            out.append(json.dumps(value, separators=(",", ":")))
    return out


def same_bytes_apart_from_wall(a, b):
    """Line by line, the same bytes once the host and every "wall_s":NUMBER are blanked."""
    import re
    def norm(path):
        with open(path) as f:
            text = f.read()
        text = re.sub(r'"wall_s":[0-9.]+', '"wall_s":_', text)
        return re.sub(r',"host":"[^"]*"\}\n', ',"host":_}\n', text, count=1)
    return norm(a) == norm(b)


def unsharded(armmon, d):
    whole = os.path.join(d, "whole.jsonl")
    proc = run([armmon, "insert", *CAMPAIGN, "--jobs", "2", "--results", whole, "--json", os.path.join(d, "whole.json")],
               expect=(0, 1))
    return whole, proc


def test_shards(armmon, d):
    whole, proc = unsharded(armmon, d)
    summary = proc.stdout.strip().splitlines()[-1]
    lines = open(whole).read().splitlines()
    header = json.loads(lines[0])
    if header["format"] != "armmon-campaign" or header["version"] != 2 or header["shard"] is not None:
        fail(f"header: {lines[0]}")
    for key in ("commit", "armmon_version", "host"):
        if not header.get(key):
            fail(f"header has no {key}: {lines[0]}")
    if header["campaign"] != {"peg": "triangle", "clearance_mm": None, "vision_error_mm": 6.35, "vision_error_deg": 5,
                              "assumed_error_mm": 6.35, "assumed_error_deg": 5, "vision_model": "uniform",
                              "start": "home", "block": "drawn", "timings": ["ideal"], "contact": "hull", "perturb": "none",
                              "trials": 3,
                              "seed": 5}:
        fail(f"campaign: {header['campaign']}")
    trials = [json.loads(x) for x in lines[1:]]
    if [t["trial"] for t in trials] != [0, 1, 2]:
        fail(f"trial indices {[t['trial'] for t in trials]}")
    for t in trials:
        run0 = t["runs"][0]
        for key in ("seed", "shape", "clearance_mm", "inserted"):
            if key not in t:
                fail(f"trial record has no {key}")
        if t["clearance_mm"] != 0.25 or run0["timing"] != "ideal" or not run0["ran"]:
            fail(f"trial record: {t}")
        for key in ("outcome", "inserted", "self_judged", "failed_stage", "time_s", "peak_force_N", "stages", "world",
                    "wall_s"):
            if key not in run0:
                fail(f"run record has no {key}: {run0}")
        world = run0["world"]
        v = world["vision_error"]
        if not all(isinstance(v[k], (int, float)) for k in ("x_mm", "y_mm", "yaw_deg")):
            fail(f"vision error not recorded: {world}")
        if (v["x_mm"] ** 2 + v["y_mm"] ** 2) ** 0.5 > 6.35 + 1e-3 or abs(v["yaw_deg"]) > 5 + 1e-3:
            fail(f"vision error outside its bound: {v}")
        p, b = world["perturbation"], world["block_pose"]
        if p["level"] != "none" or p["friction"] != 0.3 or p["converter_bits"] != 0 or not b["drawn"]:
            fail(f"world: {world}")
        if abs(b["x_mm"] - 550) > 60 or abs(b["y_mm"] + 150) > 60 or world["clocks"] != {"sensor_ppm": 0, "controller_ppm": 0}:
            fail(f"world (block region, ideal clocks): {world}")
        if len(run0["stages"]) != 4 or not all("stage" in s and "end" in s for s in run0["stages"]):
            fail(f"stages: {run0['stages']}")
    if len({json.dumps(t["runs"][0]["world"]["vision_error"]) for t in trials}) != 3:
        fail("every trial drew the same vision error")
    if len({json.dumps(t["runs"][0]["world"]["block_pose"]) for t in trials}) != 3:
        fail("every trial drew the same block pose")
    # The summary line's counts agree with the file, and `campaign summary` derives the same line from it.
    inserted = sum(t["inserted"] for t in trials)
    if not summary.startswith(f"triangle: inserted {inserted}/3 (ideal {inserted}/3)"):
        fail(f"summary line: {summary}")
    again = run([armmon, "campaign", "summary", whole], expect=0).stdout.strip()
    if again != summary:
        fail(f"campaign summary says\n  {again}\ninsert said\n  {summary}")
    legacy = json.load(open(os.path.join(d, "whole.json")))
    if legacy["trials"] != 3 or legacy["inserted"] != inserted or len(legacy["results"]) != 3:
        fail(f"--json summary: {legacy}")
    # Shards 1..N, for two splits, merged: the unsharded file.
    for n in (2, 3):
        files = []
        for k in range(1, n + 1):
            f = os.path.join(d, f"shard-{k}-of-{n}.jsonl")
            traces = os.path.join(d, f"traces-{k}-of-{n}")
            proc = run([armmon, "insert", *CAMPAIGN, "--shard", f"{k}/{n}", "--results", f, "--trace-dir", traces,
                        "--keep-traces", "failed" if k == 1 else "all"], expect=(0, 1))
            records = [json.loads(x) for x in open(f).read().splitlines()[1:]]
            kept = sorted(os.listdir(traces))
            want = sorted(f"trial-{t['trial']}-ideal.csv" for t in records if k != 1 or not t["inserted"])
            if kept != want:
                fail(f"shard {k}/{n} kept traces {kept}, expected {want}")
            got = [json.loads(x)["trial"] for x in open(f).read().splitlines()[1:]]
            if got != list(range(k - 1, 3, n)):
                fail(f"shard {k}/{n} ran trials {got}")
            if f"shard {k}/{n} of 3 trials" not in proc.stdout:
                fail(f"shard summary: {proc.stdout}")
            files.append(f)
        merged = os.path.join(d, f"merged-{n}.jsonl")
        run([armmon, "campaign", "merge", *reversed(files), "-o", merged], expect=0)
        if not same_bytes_apart_from_wall(merged, whole):
            fail(f"shards 1..{n} merged differ from the unsharded run:\n{open(merged).read()}\n{open(whole).read()}")
        if stripped(merged) != stripped(whole):
            fail("merged differs")
        run([armmon, "campaign", "compare", merged, whole], expect=0)
    # `campaign rerun` spells out the command behind a file: run, it writes the same file again.
    again = os.path.join(d, "again-3-of-3.jsonl")
    cmd = run([armmon, "campaign", "rerun", os.path.join(d, "shard-3-of-3.jsonl"), "--results", again],
              expect=0).stdout.strip()
    if not cmd.startswith("armmon insert --peg triangle ") or " --shard 3/3 " not in cmd:
        fail(f"campaign rerun: {cmd}")
    run(["sh", "-c", f"{armmon} {cmd.split(' ', 1)[1]}"], expect=(0, 1))
    if not same_bytes_apart_from_wall(again, os.path.join(d, "shard-3-of-3.jsonl")):
        fail(f"the re-run of shard 3/3 differs:\n{open(again).read()}")
    # A shard that dies (killed after its first trial): the merge names it and prints the command that re-runs it
    # alone; that command's file completes the merge.
    died = os.path.join(d, "died-1-of-2.jsonl")
    victim = subprocess.Popen([armmon, "insert", *CAMPAIGN, "--shard", "1/2", "--results", died],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and victim.poll() is None:
        if os.path.exists(died) and open(died).read().count("\n") >= 2:
            break
        time.sleep(0.02)
    os.killpg(victim.pid, signal.SIGKILL)
    victim.wait()
    proc = run([armmon, "campaign", "merge", died, os.path.join(d, "shard-2-of-2.jsonl")], expect=2)
    prefix = "re-run it alone: armmon "
    if "(shard 1/2) is incomplete: 1 of 2 trials, first missing 2" not in proc.stderr or prefix not in proc.stderr:
        fail(f"merge of a killed shard: {proc.stderr}")
    rerun = proc.stderr.split(prefix, 1)[1].rstrip().rstrip(")")
    run(["sh", "-c", f"{armmon} {rerun}"], expect=(0, 1))
    run([armmon, "campaign", "merge", died, os.path.join(d, "shard-2-of-2.jsonl"), "-o", os.path.join(d, "m.jsonl")],
        expect=0)
    if not same_bytes_apart_from_wall(os.path.join(d, "m.jsonl"), whole):
        fail("the killed shard, re-run alone, does not merge into the unsharded run")
    # compare notices a changed outcome.
    bad = os.path.join(d, "changed.jsonl")
    text = open(whole).read()
    changed = text.replace('"inserted":true', '"inserted":false', 1) if '"inserted":true' in text else \
        text.replace('"inserted":false', '"inserted":true', 1)
    open(bad, "w").write(changed)
    run([armmon, "campaign", "compare", bad, whole], expect=1)


def header(k=None, n=None, seed=5, trials=3):
    # Version 1 (before the drawn world): still read and merged.
    shard = None if k is None else {"k": k, "n": n, "split": "round-robin"}
    return json.dumps({"format": "armmon-campaign", "version": 1,
                       "campaign": {"peg": "triangle", "clearance_mm": None, "vision_error_mm": 6.35,
                                    "vision_error_deg": 5, "timings": ["ideal"], "perturb": "none", "trials": trials,
                                    "seed": seed},
                       "commit": "x", "armmon_version": "0.1.0", "shard": shard, "host": "h"},
                      separators=(",", ":")) + "\n"


def trial(i):
    return json.dumps({"trial": i, "seed": 100 + i, "shape": "triangle", "clearance_mm": 0.25, "inserted": True,
                       "runs": [{"timing": "ideal", "ran": True, "inserted": True, "time_s": 1.0, "peak_force_N": 2.0,
                                 "wall_s": 0.5}]}, separators=(",", ":")) + "\n"


def write(d, name, text):
    path = os.path.join(d, name)
    with open(path, "w") as f:
        f.write(text)
    return path


def refused(armmon, files, pattern):
    proc = run([armmon, "campaign", "merge", *files], expect=2)
    err = proc.stderr.strip()
    if "\n" in err or pattern not in err or proc.stdout:
        fail(f"merge {files}: expected one line with '{pattern}', got:\n{proc.stderr}")


def test_refusals(armmon, d):
    s1 = write(d, "s1.jsonl", header(1, 2) + trial(0) + trial(2))
    s2 = write(d, "s2.jsonl", header(2, 2) + trial(1))
    other = write(d, "other.jsonl", header(2, 2, seed=6) + trial(1))
    cut = write(d, "cut.jsonl", header(1, 2) + trial(0) + '{"trial":2,"se')
    short = write(d, "short.jsonl", header(1, 2) + trial(0))
    third = write(d, "third.jsonl", header(1, 3) + trial(0))
    junk = write(d, "junk.txt", "hello\n")
    run([armmon, "campaign", "merge", s1, s2], expect=0)
    refused(armmon, [s1, other], "are of different campaigns (seed 5 vs 6)")
    refused(armmon, [s1, s2, s2], "shard 2/2 given twice")
    refused(armmon, [s1], "missing shard 2/2 of 2")
    refused(armmon, [s1, third], "different splits")
    refused(armmon, [cut, s2], "cut.jsonl:3: not a trial record")
    refused(armmon, [short, s2], "(shard 1/2) is incomplete: 1 of 2 trials, first missing 2 (re-run it alone: "
                                 "armmon insert --peg triangle --vision-error 6.35,5 --timing ideal --trials 3 --seed 5 "
                                 "--assumed-error 6.35,5 --start over-hole --block fixed --shard 1/2 --results")
    refused(armmon, [junk], "not an armmon campaign file")
    refused(armmon, [os.path.join(d, "absent.jsonl")], "absent.jsonl: cannot read")
    refused(armmon, [], "which files")


def test_options(armmon, d):
    cases = [
        (["--peg", "square", "--shard", "0/3"], "--shard: shard 0/3: K must be from 1 to N"),
        (["--peg", "square", "--shard", "4/3"], "--shard: shard 4/3"),
        (["--peg", "square", "--shard", "2"], "--shard: expected K/N"),
        (["--peg", "square", "--shard", "1/2", "--only", "1"], "--only and --shard"),
        (["--peg", "square", "--only", "1", "--results", "x.jsonl"], "--only and --results"),
        (["--peg", "square", "--keep-traces", "some"], "--keep-traces: expected all or failed"),
        (["--peg", "square", "--trials", "0"], "--trials: expected an integer from 1"),
        (["--peg", "square", "--seed", "-1"], "--seed: expected a non-negative integer"),
        (["--peg", "square", "--vision-error", "6"], "--vision-error: expected MM,DEG"),
        (["--peg", "square", "--timing", "fast"], "--timing: expected paper, ideal, modern, both or a comma-separated list"),
        (["--peg", "square", "--frobnicate"], "unknown option or argument '--frobnicate'"),
        (["--peg", "square", "--results"], "--results: missing value"),
        (["--trials", "3"], "which peg?"),
    ]
    for args, pattern in cases:
        proc = run([armmon, "insert", *args], expect=2)
        err = proc.stderr.strip()
        if "\n" in err or pattern not in err:
            fail(f"insert {args}: expected one line with '{pattern}', got:\n{proc.stderr}")
    proc = run([armmon, "insert", "--peg", "square", "--timing", "ideal", "--trials", "1",
                "--results", os.path.join(d, "no-such-dir", "x.jsonl")], expect=2)
    if "--results: cannot write" not in proc.stderr:
        fail(f"unwritable --results: {proc.stderr}")
    run([armmon, "campaign", "frob"], expect=2)


def test_sweepfile(armmon, d):
    sys.path.insert(0, os.path.join(ROOT, "tools"))
    import sweep as sweeps
    plain = write(d, "a.sweep", "shapes triangle '(rectangle 40 20)'  # two\nclearances default 0.05\n"
                                "vision-errors 6.35,5 9,7\ntimings both ideal\ntrials 4\nshards 2\nseed 9\n")
    scheme = write(d, "b.sweep", "; the same, as Scheme\n(sweep (shapes triangle (rectangle 40 20)) (clearances default 0.05)"
                                 "\n (vision-errors 6.35,5 9,7) (timings both ideal) (trials 4) (shards 2) (seed 9))\n")
    a, b = sweeps.read_sweep(plain), sweeps.read_sweep(scheme)
    if a != b:
        fail(f"plain and Scheme sweeps differ: {a} vs {b}")
    cells = sweeps.cells(a)
    if len(cells) != 16 or cells[0]["name"] != "triangle-cdefault-v6.35x5-both":
        fail(f"cells: {[c['name'] for c in cells]}")
    if len({c["name"] for c in cells}) != 16:
        fail("cell names collide")
    tasks = sweeps.tasks(a, d, armmon)
    if len(tasks) != 32 or [t["size"] for t in tasks[:2]] != [2, 2] or "--shard 2/2" not in tasks[1]["line"]:
        fail(f"tasks: {tasks[:2]}")
    if "--clearance 0.05" not in tasks[8]["line"] or "'(rectangle 40 20)'" not in tasks[-1]["line"]:
        fail(f"task lines: {tasks[8]['line']} / {tasks[-1]['line']}")
    for text, pattern in [("shapes square\nfriction 0.3\n", ":2: unknown axis or setting 'friction'"),
                          ("shapes square\ntrials 0\n", ":2: 'trials' takes one positive integer"),
                          ("shapes square\ntimings fast\n", "timing 'fast'"),
                          ("shapes square\nperturbations wide\n", "only none until"),
                          ("shapes square square\n", "repeats a value"),
                          ("trials 3\n", "no shapes"),
                          ("shapes square\ntrials 2\nshards 3\n", "3 shards of 2 trials"),
                          ("shapes square\nvision-errors 6\n", "expected MM,DEG"),
                          ("(sweep (shapes square) (trials 2)", "unbalanced")]:
        path = write(d, "bad.sweep", text)
        try:
            sweeps.read_sweep(path)
        except sweeps.SweepError as e:
            if pattern not in str(e) or "\n" in str(e):
                fail(f"{text!r}: expected '{pattern}', got {e}")
            continue
        fail(f"{text!r} was accepted")
    proc = run([sys.executable, CAMPAIGNS, "sweep", path, "--armmon", armmon, "--out", os.path.join(d, "o")], expect=2)
    if "bad.sweep" not in proc.stderr:
        fail(f"campaigns.py sweep on a bad file: {proc.stderr}")


SWEEP = """# The e2e tests' sweep: one tiny cell in three shards.
shapes triangle
timings ideal
trials 3
shards 3
seed 5
"""


def sweep(armmon, d, engine, extra):
    path = write(d, "tiny.sweep", SWEEP)
    out = os.path.join(d, f"sweep-{engine}")
    shutil.rmtree(out, ignore_errors=True)
    proc = run([sys.executable, CAMPAIGNS, "sweep", path, "--engine", engine, "--out", out, "--armmon", armmon,
                *extra], expect=0)
    sys.stdout.write(proc.stdout + proc.stderr)
    merged = os.path.join(out, "triangle-cdefault-v6.35x5-ideal.jsonl")
    if not os.path.exists(merged):
        fail(f"no merged file {merged}")
    if "sweep: 3/3 trials done" not in proc.stderr and engine != "slurm":
        fail(f"no progress line: {proc.stderr}")
    if not os.path.exists(os.path.join(out, "report", "results.md")):
        fail("no report")
    return out, merged


def test_parallel(armmon, d):
    if not shutil.which("parallel"):
        fail("GNU parallel is not installed (tools/setup.sh installs it)")
    whole, _ = unsharded(armmon, d)
    out, merged = sweep(armmon, d, "parallel", ["--sshlogin", ":", "--jobs", "2"])
    if not same_bytes_apart_from_wall(merged, whole):
        fail(f"the parallel sweep's merged file differs from the unsharded run")
    joblog = open(os.path.join(out, "parallel.joblog")).read().splitlines()
    if len(joblog) != 4 or not all(line.split("\t")[6] == "0" for line in joblog[1:]):
        fail(f"parallel's joblog: {joblog}")
    # Resuming: a lost shard is re-run alone; the others are kept.
    os.remove(os.path.join(out, "cells", "triangle-cdefault-v6.35x5-ideal", "shard-2-of-3.jsonl"))
    proc = run([armmon, "campaign", "merge", *sorted(
        os.path.join(out, "cells", "triangle-cdefault-v6.35x5-ideal", f) for f in ("shard-1-of-3.jsonl",
                                                                                   "shard-3-of-3.jsonl"))], expect=2)
    if "missing shard 2/3 of 3" not in proc.stderr:
        fail(f"merge of a lost shard: {proc.stderr}")
    hosts = write(d, "hosts.txt", "# GNU parallel's --sshloginfile: this machine, one task at a time\n1/:\n")
    proc = run([sys.executable, CAMPAIGNS, "sweep", os.path.join(d, "tiny.sweep"), "--engine", "parallel",
                "--sshloginfile", hosts, "--out", out, "--armmon", armmon, "--no-report"], expect=0)
    if "1 of 3 shards to run" not in proc.stdout:
        fail(f"resume did not re-run the lost shard alone: {proc.stdout}")
    joblog = open(os.path.join(out, "parallel.joblog")).read().splitlines()
    if len(joblog) != 2 or "shard-2-of-3" not in joblog[1]:
        fail(f"the re-run's joblog: {joblog}")
    if not same_bytes_apart_from_wall(merged, whole):
        fail("after re-running the lost shard the merge differs")


# --- A single-node Slurm, started here ---

SLURM_CONF = """ClusterName=armmontest
SlurmctldHost={host}(127.0.0.1)
SlurmctldPort={ctld_port}
SlurmdPort={d_port}
AuthType=auth/munge
AuthInfo=socket={munge_socket}
CredType=cred/munge
SlurmUser=root
SlurmdUser=root
StateSaveLocation={d}/state
SlurmdSpoolDir={d}/spool
SlurmctldPidFile={d}/slurmctld.pid
SlurmdPidFile={d}/slurmd.pid
SlurmctldLogFile={d}/slurmctld.log
SlurmdLogFile={d}/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
MpiDefault=none
ReturnToService=2
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SlurmctldTimeout=30
SlurmdTimeout=30
InactiveLimit=0
MinJobAge=300
KillWait=5
Waittime=0
NodeName={host} NodeAddr=127.0.0.1 CPUs={cpus} State=UNKNOWN
PartitionName=test Nodes={host} Default=YES MaxTime=INFINITE State=UP OverSubscribe=NO
"""


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Slurm:
    """munged, slurmctld and slurmd on this machine, with their own key, configuration and ports, in a temp dir."""

    def __init__(self, d):
        self.d = d
        self.procs = []
        self.env = dict(os.environ)

    def start(self):
        d = self.d
        for sub in ("state", "spool", "munge"):
            os.makedirs(os.path.join(d, sub), exist_ok=True)
        key = os.path.join(d, "munge", "munge.key")
        with open(key, "wb") as f:
            f.write(os.urandom(1024))
        os.chmod(key, 0o400)
        os.chmod(os.path.join(d, "munge"), 0o700)
        self.munge_socket = os.path.join(d, "munge", "munge.socket")
        self.daemon(["munged", "--foreground", "--force", f"--key-file={key}", f"--socket={self.munge_socket}",
                     f"--pid-file={d}/munge/munged.pid", f"--log-file={d}/munge/munged.log",
                     f"--seed-file={d}/munge/munged.seed"])
        self.wait_for(lambda: os.path.exists(self.munge_socket), "munged's socket")
        host = socket.gethostname().split(".")[0]
        conf = os.path.join(d, "slurm.conf")
        with open(conf, "w") as f:
            f.write(SLURM_CONF.format(host=host, ctld_port=free_port(), d_port=free_port(), d=d,
                                      munge_socket=self.munge_socket, cpus=os.cpu_count() or 1))
        self.env["SLURM_CONF"] = conf
        os.environ["SLURM_CONF"] = conf
        self.daemon(["slurmctld", "-D", "-i", "-f", conf])
        self.daemon(["slurmd", "-D", "-f", conf, "-N", host])
        self.wait_for(self.node_idle, "the node to come up idle", timeout=60)

    def daemon(self, cmd):
        log = open(os.path.join(self.d, os.path.basename(cmd[0]) + ".out"), "w")
        self.procs.append(subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, env=self.env,
                                           start_new_session=True))

    def node_idle(self):
        for p in self.procs:
            if p.poll() is not None:
                fail(f"{p.args[0]} exited with {p.returncode}: {self.logs()}")
        proc = subprocess.run(["sinfo", "-h", "-o", "%T"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                              env=self.env)
        return proc.returncode == 0 and "idle" in proc.stdout

    def wait_for(self, ready, what, timeout=20):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if ready():
                return
            time.sleep(0.5)
        fail(f"timed out waiting for {what}: {self.logs()}")

    def logs(self):
        out = []
        for name in ("munged.out", "munge/munged.log", "slurmctld.log", "slurmd.log", "slurmctld.out", "slurmd.out"):
            path = os.path.join(self.d, name)
            if os.path.exists(path):
                out.append(f"--- {name}\n" + open(path).read()[-2000:])
        return "\n".join(out)

    def stop(self):
        for p in reversed(self.procs):  # only the daemons this test started, by their process ids
            if p.poll() is None:
                os.killpg(p.pid, signal.SIGTERM)
        for p in reversed(self.procs):
            try:
                p.wait(timeout=15)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
                p.wait()


def test_slurm(armmon, d):
    if os.geteuid() != 0:
        print("skipped: starting slurmctld, slurmd and munged needs root")
        sys.exit(SKIP)
    for tool in ("munged", "slurmctld", "slurmd", "sbatch", "sinfo"):
        if not shutil.which(tool):
            fail(f"{tool} is not installed (tools/setup.sh installs slurm-wlm and munge)")
    _, local = sweep(armmon, d, "local", ["--jobs", "2"])
    slurm = Slurm(tempfile.mkdtemp(prefix="slurm-", dir=d))
    try:
        slurm.start()
        out, merged = sweep(armmon, d, "slurm", [])
        script = open(os.path.join(out, "sweep.sbatch")).read()
        if "#SBATCH --array=1,2,3" not in script:
            fail("the kept batch script does not name the array")
        print(script)
        if not os.path.exists(os.path.join(out, "merge.sbatch")):
            fail("no merge.sbatch kept")
        outs = [f for f in os.listdir(os.path.join(out, "slurm")) if f.startswith("task-")]
        if len(outs) != 3:
            fail(f"expected 3 array tasks' outputs, found {outs}: {slurm.logs()}")
    finally:
        slurm.stop()
    if not same_bytes_apart_from_wall(merged, local):
        fail(f"the Slurm sweep's merged file differs from the local run's:\n{open(merged).read()}\n{open(local).read()}")


def main():
    if len(sys.argv) != 4:
        print(__doc__)
        return 2
    what, armmon, d = sys.argv[1], os.path.abspath(sys.argv[2]), os.path.abspath(sys.argv[3])
    shutil.rmtree(d, ignore_errors=True)
    os.makedirs(d)
    os.environ["GUILE_AUTO_COMPILE"] = "0"
    {"shards": test_shards, "refusals": test_refusals, "sweepfile": test_sweepfile, "options": test_options, "parallel": test_parallel,
     "slurm": test_slurm}[what](armmon, d)
    print("ok")
    return 0


if __name__ == "__main__":
    sys.exit(main())
