#!/bin/sh
# A variant of a campaign file (tests and benches derive theirs from scenarios/campaigns/smoke.toml,
# so that the campaign is defined once): the campaign with each named axis's values / range /
# count lines replaced, a [task] table appended if given, and its relative scenario paths made
# absolute, so that the variant can be written anywhere.
# Usage: scripts/campaign-variant.sh CAMPAIGN.toml [AXIS='TOML lines']... [task='TOML lines'] > OUT.toml
#   e.g. scripts/campaign-variant.sh scenarios/campaigns/smoke.toml offset_ms='range = [5, 30]
#        count = 12' duration_s='values = [12]'
# An AXIS the campaign does not have is an error (exit 2).
set -eu
[ $# -ge 1 ] || { echo "usage: $0 CAMPAIGN.toml [AXIS='TOML lines']... [task='TOML lines']" >&2; exit 2; }
campaign=$1
shift
folder=$(cd "$(dirname "$campaign")" && pwd)
awk -v folder="$folder" -v nvar=$# '
  BEGIN {
    for (i = 1; i <= nvar; ++i) {
      arg = ARGV[i]; eq = index(arg, "=")
      if (eq < 2) { print "campaign-variant.sh: " arg ": give AXIS=TOML" > "/dev/stderr"; exit 2 }
      name = substr(arg, 1, eq - 1); lines[name] = substr(arg, eq + 1); pending[name] = 1
      delete ARGV[i]
    }
  }
  /^\[/ { axis = "" }
  /^name *= */ { axis = $0; sub(/^name *= */, "", axis); gsub(/["\047]/, "", axis) }
  /^scenarios *= */ {  # the strings are the even fields between quotes
    n = split($0, part, "\""); line = part[1]
    for (k = 2; k <= n; ++k) line = line "\"" ((k % 2 == 0 && part[k] !~ /^\//) ? folder "/" : "") part[k]
    $0 = line
  }
  axis in lines && /^(values|range|count|scale) *=/ {
    if (pending[axis]) { print lines[axis]; pending[axis] = 0 }
    next
  }
  /^\[task\]/ && ("task" in lines) { skipping = 1; next }
  skipping && /^\[/ { skipping = 0 }
  skipping { next }
  { print }
  END {
    if ("task" in lines) { print "[task]"; print lines["task"]; pending["task"] = 0 }
    for (name in pending) if (pending[name]) { print "campaign-variant.sh: no axis named " name > "/dev/stderr"; exit 2 }
  }' "$@" "$campaign"
