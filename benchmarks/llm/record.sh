#!/usr/bin/env bash
# Records zero-shot LEACL curricula for the paper's five tasks through the exchange folder
# (paste mode, docs/llm.md): a language model answers each req-NNN.md in resp-NNN.txt. Then
# checks that every plan replays byte-identically from the cache with zero requests.
#   MODEL="<who answers>" bash benchmarks/llm/record.sh
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/../.."
here=benchmarks/llm
: "${MODEL:?set MODEL to the name of the answering model}"
export LEACL_LLM_CACHE="$here/cache" LEACL_LLM_BASE_URL="" LEACL_LLM_MODEL=""
tasks=(
  "drawer|libero_90/KITCHEN_SCENE1_open_the_bottom_drawer_of_the_cabinet.bddl|open the bottom drawer of the cabinet"
  "bowl|libero_90/KITCHEN_SCENE7_put_the_white_bowl_on_the_plate.bddl|put the white bowl on the plate"
  "ketchup|libero_90/LIVING_ROOM_SCENE1_pick_up_the_ketchup_and_put_it_in_the_basket.bddl|pick up the ketchup and put it in the basket"
  "moka|libero_10/KITCHEN_SCENE3_turn_on_the_stove_and_put_the_moka_pot_on_it.bddl|turn on the stove and put the moka pot on it"
  "mug|libero_10/KITCHEN_SCENE6_put_the_yellow_and_white_mug_in_the_microwave_and_close_it.bddl|put the yellow and white mug in the microwave and close it"
)
for entry in "${tasks[@]}"; do
  IFS="|" read -r name key goal <<<"$entry"
  if [[ ! -f "$here/$name/plan.yaml" ]]; then
    python3 -m leacl plan "$goal" --scene "$key" --model "$MODEL" \
      --exchange "$here/exchange/$name" --out "$here/$name/plan.yaml" || echo "FAILED: $name"
  fi
done
replay=$(mktemp -d)
for entry in "${tasks[@]}"; do
  IFS="|" read -r name key goal <<<"$entry"
  [[ -f "$here/$name/plan.yaml" ]] || continue
  python3 -m leacl plan "$goal" --scene "$key" --model "$MODEL" --cache-mode replay \
    --out "$replay/$name.yaml" >/dev/null
  cmp "$replay/$name.yaml" "$here/$name/plan.yaml" && echo "replay identical: $name"
done
touch "$here/exchange/ALL_DONE"
