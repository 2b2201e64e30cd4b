#!/bin/sh
# kill -9 at random moments, then --resume, until the campaign is complete; the database must
# then hold every run exactly once, each identical to an uninterrupted campaign's.
# Usage: kill_and_resume.sh CLI CAMPAIGN.toml WORK_DIR SEED
set -u
cli=$1 config=$2 work=$3 seed=$4
# Enough runs (2 x draws) that the kills land mid-campaign on a fast idle machine too.
draws=${5:-1500}
py=/usr/bin/python3
here=$(dirname "$0")
rm -rf "$work" && mkdir -p "$work" || exit 1
timeout 300 "$cli" campaign --config "$config" --runs "$draws" --out "$work/reference" --quiet >/dev/null || exit 1
runs=$($py -c "import sqlite3,sys; print(sqlite3.connect(sys.argv[1]).execute('SELECT run_count FROM campaign').fetchone()[0])" "$work/reference/campaign.sqlite") || exit 1
# Kill delays in ms, seeded: early (during creation), mid-run, late.
delays=$($py -c "import random,sys; r=random.Random(int(sys.argv[1])); print(' '.join(str(r.randint(20, 900)) for _ in range(4)))" "$seed")
first=1
kills=0
midrun=0
for delay in $delays; do
  if [ $first -eq 1 ]; then
    "$cli" campaign --config "$config" --runs "$draws" --out "$work/killed" --quiet --batch 16 >/dev/null 2>&1 &
    first=0
  else
    "$cli" campaign --resume --out "$work/killed" --quiet --batch 16 >/dev/null 2>&1 &
  fi
  pid=$!
  sleep "$($py -c "print($delay / 1000)")"
  if kill -9 "$pid" 2>/dev/null; then kills=$((kills + 1)); fi
  wait "$pid" 2>/dev/null
  if [ -e "$work/killed/campaign.sqlite" ]; then
    stored=$($py -c "import sqlite3,sys; print(sqlite3.connect(sys.argv[1], timeout=10).execute('SELECT COUNT(*) FROM runs').fetchone()[0])" "$work/killed/campaign.sqlite" 2>/dev/null || echo 0)
    if [ "$stored" -gt 0 ] && [ "$stored" -lt "$runs" ]; then midrun=$((midrun + 1)); fi
  fi
  if [ ! -e "$work/killed/campaign.sqlite" ]; then first=1; rm -rf "$work/killed"; fi
done
echo "killed $kills times, $midrun of them mid-campaign"
if [ $midrun -eq 0 ]; then echo "no kill landed mid-campaign: the test proved nothing"; exit 1; fi
if [ ! -e "$work/killed/campaign.sqlite" ]; then
  timeout 300 "$cli" campaign --config "$config" --runs "$draws" --out "$work/killed" --quiet >/dev/null || exit 1
else
  timeout 300 "$cli" campaign --resume --out "$work/killed" --quiet || exit 1
fi
$py "$here/compare_databases.py" "$work/reference/campaign.sqlite" "$work/killed/campaign.sqlite" --expect-runs "$runs"
