# Kill a study command mid-run. Source this file, then:
#   kill_mid_run DIR K CMD...   runs CMD in the background, waits until DIR/points holds K finished point
#                               files (at most 60 s: a deadline that only turns a hang into a kill), kills
#                               it with SIGKILL and sets FINISHED to the number of point files then present.

kill_mid_run() {
  local dir=$1 k=$2 pid n
  shift 2
  "$@" &
  pid=$!
  for _ in $(seq 1 1200); do
    n=$(ls "$dir/points" 2>/dev/null | grep -c '^p.*\.json$' || true)
    [ "$n" -ge "$k" ] && break
    sleep 0.05
  done
  kill -9 "$pid"
  wait "$pid" 2>/dev/null || true
  FINISHED=$(ls "$dir/points" | grep -c '^p.*\.json$')
}
