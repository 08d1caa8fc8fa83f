#!/usr/bin/env bash
# handoff_probe.sh COMMIT [SETTLE]: train task 1's team plan (seed 0) on the code of COMMIT (a git
# worktree under /work/bisect) until 60k env steps after its stage switch (or 320k), then print
# where the switch came and open_drawer's training success in its first eight records: how well
# the reach's end states hand over to the pull. SETTLE=0 first sets LiberoEnv's
# settle_init_states default to False in that worktree (commits from 9a2524a on).
# Results: benchmarks/results/handoff_probe.md. Run it alone: it ends the run by killing every
# multiprocessing forkserver on the machine.
set -u
c=$1
settle=${2:-1}
wt=/work/bisect/wt_${c}_settle$settle; out=/work/bisect/run_${c}_settle$settle
mkdir -p /work/bisect
if [ ! -d $wt ]; then
  git -C "$(dirname "$0")/.." worktree add -q $wt $c
  if [ "$settle" = 0 ]; then
    sed -i 's/settle_init_states: bool = True,/settle_init_states: bool = False,/' $wt/src/leacl/sim/env.py
    grep -q "settle_init_states: bool = False" $wt/src/leacl/sim/env.py || { echo "no settle setting at $c"; exit 1; }
  fi
fi
rm -rf $out
( cd $wt && MUJOCO_GL=egl PYTHONPATH=$wt/src timeout 480 python3 -m leacl train \
   libero_90/KITCHEN_SCENE1_open_the_bottom_drawer_of_the_cabinet.bddl --seed 0 --steps 500000 \
   --out $out > $out.log 2>&1 ) &
pid=$!
while kill -0 $pid 2>/dev/null; do
  sleep 15
  python3 - "$out" <<'PY' && { pkill -P $pid; pkill -f "out $out"; sleep 2; pkill -f multiprocessing.forkserver; break; }
import json, sys
try: h = json.load(open(sys.argv[1] + "/history.json"))
except Exception: sys.exit(1)
sw = next((r["steps"] for r in h if r.get("curriculum/stage", 0) >= 1), None)
sys.exit(0 if (sw is not None and h[-1]["steps"] >= sw + 60000) or h[-1]["steps"] >= 320000 else 1)
PY
done
wait $pid 2>/dev/null
python3 - "$out" "$c" <<'PY'
import json, sys
h = json.load(open(sys.argv[1] + "/history.json"))
sw = next((r["steps"] for r in h if r.get("curriculum/stage", 0) >= 1), None)
opens = [round(r["success/open_drawer"], 2) for r in h if "success/open_drawer" in r]
print(sys.argv[2], "switch", sw, "last", h[-1]["steps"], "open", opens[:8])
PY
