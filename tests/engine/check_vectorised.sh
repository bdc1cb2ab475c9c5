#!/usr/bin/env bash
# Checks that the hot loops of the step are vectorised in the built engine library: every
# instantiation of each function below must hold at least its minimum of packed-double
# arithmetic instructions ([v]mulpd, addpd, subpd, divpd, sqrtpd); a scalar build of them holds
# 0 to 4. A change that leaves such a loop scalar keeps every result and cost up to 1.7x of the
# step at lab sizes (it happened to the bonded loop and went unnoticed for a week), so only the
# object code shows it.
#   check_vectorised.sh libdem_engine.a
set -euo pipefail
archive=$1
# function (as demangled) and its minimum; the undamped advance is the smallest loop (20-23)
checks=('RockContactLaw::run<' 40 'HookeHistoryLaw::compute(' 40 'advance_block<' 12)
listing=$(objdump -d --no-show-raw-insn -C "$archive" |
  awk '/^[0-9a-f]+ <.*>:$/ { name = $0; n[name] = 0 }
       /\t(v?(mul|add|sub|div|sqrt)pd) / { n[name]++ }
       END { for (f in n) print n[f] "\t" f }')
status=0
for ((c = 0; c < ${#checks[@]}; c += 2)); do
  f=${checks[c]} min=${checks[c + 1]}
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
