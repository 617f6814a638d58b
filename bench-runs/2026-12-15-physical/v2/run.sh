#!/usr/bin/env bash
# The starter suite in physics after the layout fixes: GT and symbolic planners in paper and
# closed-loop mode, and the LLM planner with images against the local oracle model server.
set -u
cd "$(dirname "$0")/../../.."
out=bench-runs/2026-12-15-physical/v2
bin=target/release/cerebra
git rev-parse --short HEAD > $out/commit.txt
run() { # name, args...
  local name=$1; shift
  local t0=$(date +%s)
  $bin eval --backend physical --no-progress --journal $out/$name.journal.jsonl "$@" \
    --output-format json > $out/$name.results.json 2> $out/$name.log
  $bin eval --backend physical --no-progress --journal $out/$name.journal.jsonl "$@" > $out/$name.md 2>/dev/null
  echo "$name $(( $(date +%s) - t0 )) s" >> $out/walltimes.txt
}
rm -f $out/walltimes.txt
run paper-gt --planner gt --switching anchor --trials 2 --observation symbolic
run paper-symbolic --planner symbolic --switching anchor --trials 2 --observation symbolic
run closed-gt --planner gt --switching free --trials 1 --observation symbolic
run closed-symbolic --planner symbolic --switching free --trials 1 --observation symbolic
target/release/examples/oracle_model suite/starter > $out/oracle.url 2> $out/oracle.log &
oracle=$!
sleep 1
url=$(cat $out/oracle.url)
run paper-llm-images --planner llm --llm-base-url "$url" --llm-model oracle --switching anchor --trials 1 --observation images --report $out/paper-llm-images-report --video
run closed-llm-images --planner llm --llm-base-url "$url" --llm-model oracle --switching free --trials 1 --observation images
kill $oracle
echo ALLDONE >> $out/walltimes.txt
