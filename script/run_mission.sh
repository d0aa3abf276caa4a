#!/usr/bin/env bash
# The report's mission, headless and as fast as possible: simulator, map server, APPlanner2D, PController and
# Manager in main.launch, with the wind and the 10% model error; records a bag, then prints the evaluation and
# writes the figures. Installs and builds what it needs first (script/env.sh).
# Usage: bash script/run_mission.sh [OUTPUT_FOLDER] [extra main.launch args, e.g. controller:=Controller]
set -uo pipefail
case "${1:-}" in -h|--help) sed -n '2,/^set /p' "$0" | sed '$d; s/^# \{0,1\}//'; exit 0;; esac
source "$(dirname "${BASH_SOURCE[0]}")/env.sh" || exit 1
out=${1:-$QC_ROOT/results/mission-$(date +%Y%m%d-%H%M%S)}
shift || true
mkdir -p "$out"
out=$(cd "$out" && pwd)
echo "[quad_control] flying the mission; results in $out"
SECONDS=0
# launch_checked is roslaunch with an exit status: 3 when the mission is not completed, 1 when a required node
# (simulator, map server, monitor, recorder) failed; roslaunch itself always says 0.
rosrun quad_control launch_checked quad_control main.launch rtf:=0 exit_on_done:=true \
  record:="$out/mission.bag" output_dir:="$out" "$@" > "$out/roslaunch.log" 2>&1 &
launch=$!
wait $launch; status=$?
echo "[quad_control] the launch ended (exit $status) after ${SECONDS} s"
if [ ! -f "$out/mission.bag" ]; then
  echo "no bag was written; the last lines of $out/roslaunch.log:" >&2
  tail -n 40 "$out/roslaunch.log" >&2
  exit $(( status ? status : 1 ))
fi
echo
echo "== evaluation ($out/evaluation.txt)"
rosrun quad_control evaluate_mission "$out/mission.bag" --json "$out/evaluation_bag.json" | tee "$out/evaluation.txt"
echo
echo "== figures"
rosrun quad_control plot_mission "$out/mission.bag" --out "$out"
python3 - "$out/evaluation.json" "$status" <<'PY'
import json, sys
status = int(sys.argv[2])
try:
    result = json.load(open(sys.argv[1]))
except OSError:
    sys.exit('the mission monitor wrote no evaluation: the mission did not complete')
print(f"\nmission {'completed' if result.get('completed') else 'NOT completed'}; "
      f"real-time factor {result.get('real_time_factor', float('nan')):.2f}")
for reason in result.get('reasons', []):
    print(f'  {reason}')
sys.exit(status or (0 if result.get('completed') else 3))
PY
