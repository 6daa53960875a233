#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# A bayonet campaign (issue #16): trials of scheme/examples/bayonet-insert.scm, seeds FIRST.., under one timing, in
# the campaigns' world (docs/results.md: Gaussian vision error, --perturb nominal, start at home, the block drawn),
# one result line per trial appended to OUT, until the trial count or the stop time (UTC, HH:MM: no trial starts
# after it) is reached. The header names the command, the commit and the seeds. Seeds are FIRST, FIRST+1, ...
# themselves (the first campaign's, docs/data/bayonet/*.txt); campaigns now are `armmon insert --bayonet SPEC
# --results FILE` (JSON Lines, docs/campaigns.md), whose trial k runs seed derive_seed(--seed, k). This script
# stays for re-running given seeds (docs/bayonet.md).
#   tools/bayonet_campaign.sh ARMMON TIMING FIRST COUNT STOP OUT
set -eu
armmon=$1 timing=$2 first=$3 count=$4 stop=$5 out=$6
here=$(cd "$(dirname "$0")/.." && pwd)
command="armmon run --contact exact --bayonet default --seed S --timing $timing --vision-model gaussian --perturb nominal --start home --block drawn scheme/examples/bayonet-insert.scm"
{
  echo "# bayonet campaign: $command"
  echo "# commit $(git -C "$here" rev-parse --short HEAD), seeds from $first, timing $timing"
} > "$out"
seed=$first
last=$((first + count))
while [ "$seed" -lt "$last" ] && [ "$(date -u +%H%M)" -lt "$(echo "$stop" | tr -d :)" ]; do
  line=$(GUILE_AUTO_COMPILE=0 "$armmon" run --contact exact --bayonet default --seed "$seed" --timing "$timing" \
           --vision-model gaussian --perturb nominal --start home --block drawn \
           "$here/scheme/examples/bayonet-insert.scm" 2>&1 | grep -E '^outcome=|error' | head -1) || true
  echo "seed=$seed $line" >> "$out"
  seed=$((seed + 1))
done
