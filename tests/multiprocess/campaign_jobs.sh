#!/usr/bin/env bash
# campaign_jobs: the campaign's results do not depend on how many runs fly at once. The same
# encounters (seed 3 of two families) flown one at a time (--jobs 1, domain D) and two at a time
# on one shared domain (--jobs 2 --one-domain, domain D + 1: kept apart by the runs' identities)
# give the same campaign.csv, value by value.
# Usage: campaign_jobs.sh ROOT WORK DOMAIN
set -euo pipefail
root="$1" work="$2" domain="$3"
rm -rf "$work"
mkdir -p "$work"
common=(--seeds 1 --first-seed 3 --families static_on_lane,crossing)
/usr/bin/python3 "$root/scripts/campaign.py" "${common[@]}" --jobs 1 --domain-base "$domain" --out "$work/jobs1" \
  > "$work/jobs1.log" 2>&1 || { tail -20 "$work/jobs1.log"; echo "FAIL: the campaign with --jobs 1 failed" >&2; exit 1; }
/usr/bin/python3 "$root/scripts/campaign.py" "${common[@]}" --jobs 2 --one-domain --domain-base "$((domain + 1))" \
  --out "$work/jobs2" > "$work/jobs2.log" 2>&1 ||
  { tail -20 "$work/jobs2.log"; echo "FAIL: the campaign with --jobs 2 --one-domain failed" >&2; exit 1; }
cat "$work/jobs2/campaign.csv"
if ! cmp "$work/jobs1/campaign.csv" "$work/jobs2/campaign.csv"; then
  diff "$work/jobs1/campaign.csv" "$work/jobs2/campaign.csv" || true
  echo "FAIL: --jobs 2 on one domain gave other results than --jobs 1" >&2
  exit 1
fi
grep -q "another run is on this DDS domain" "$work"/jobs2/runs/*/*/logs/sim.log ||
  echo "campaign_jobs: note: the two jobs never overlapped on the domain"
echo "campaign_jobs: OK: campaign.csv identical for --jobs 1 and --jobs 2 --one-domain"
