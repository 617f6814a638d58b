#!/usr/bin/env bash
# The LLM planner with images against the local oracle model server, in both modes.
set -u
cd "$(dirname "$0")/../../.."
out=bench-runs/2026-12-15-physical/v2
bin=target/release/cerebra
target/release/examples/oracle_model suite/starter > $out/oracle.url 2> $out/oracle.log &
oracle=$!
sleep 1
url=$(cat $out/oracle.url)
for mode in anchor free; do
  name=$([ $mode = anchor ] && echo paper || echo closed)-llm-images
  rm -f $out/$name.*; rm -rf $out/$name-report
  extra=(); [ $mode = anchor ] && extra=(--report $out/$name-report --video)
  t0=$(date +%s)
  args=(eval --backend physical --no-progress --journal $out/$name.journal.jsonl --planner llm
        --llm-base-url "$url" --llm-model oracle --switching $mode --trials 1 --observation images)
  $bin "${args[@]}" "${extra[@]}" --output-format json > $out/$name.results.json 2> $out/$name.log
  $bin "${args[@]}" > $out/$name.md 2>/dev/null
  sed -i "/^$name /d" $out/walltimes.txt
  echo "$name $(( $(date +%s) - t0 )) s" >> $out/walltimes.txt
done
kill $oracle
