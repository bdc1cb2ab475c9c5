#!/usr/bin/env bash
# Checks that the hot loops of the step are vectorised in the built engine library: every
# instantiation of each function below must hold at least MIN packed-double arithmetic
# instructions ([v]mulpd, addpd, subpd, divpd, sqrtpd). A change that leaves such a loop scalar
# keeps every result and costs 1.4-1.7x of the step (it happened twice, unnoticed for weeks), so
# only the object code shows it.
#   check_vectorised.sh libdem_engine.a
set -euo pipefail
archive=$1
min=40
functions=('RockContactLaw::run<' 'HookeHistoryLaw::compute(' 'fused_blocks<')
listing=$(objdump -d --no-show-raw-insn -C "$archive" |
  awk '/^[0-9a-f]+ <.*>:$/ { name = $0; n[name] = 0 }
       /\t(v?(mul|add|sub|div|sqrt)pd) / { n[name]++ }
       END { for (f in n) print n[f] "\t" f }')
status=0
for f in "${functions[@]}"; do
  # The scalar exact path of the rock law is a lambda inside run: not one of the loops.
  found=$(grep -F -- "$f" <<<"$listing" | grep -v -F '{lambda' || true)
  if [[ -z $found ]]; then
    echo "no function matching '$f' in $archive"; status=1; continue
  fi
  while IFS=$'\t' read -r count name; do
    short=$(sed -E 's/^[0-9a-f]+ <//; s/>:$//' <<<"$name" | cut -c1-110)
    if (( count < min )); then
      echo "NOT VECTORISED: $short has $count packed-double instructions (at least $min expected)"; status=1
    else
      echo "vectorised: $short ($count packed-double instructions)"
    fi
  done <<<"$found"
done
exit $status
