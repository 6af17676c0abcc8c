# Sourced by the ROS integration tests: a rosmaster of their own on a free port, the processes
# they start stopped at exit, and a wait for a subscription. Call start_master after cd-ing into
# the work directory.
py=/usr/bin/python3   # Debian's, which has the ROS modules (another python3 may come first on PATH).
# These tests play bags in real time and check the node's timing: no test that loads every core
# on purpose (MapperDeterminism, which takes this lock exclusively) runs beside them.
if [ -n "${FUSIONMAP_MACHINE_LOCK:-}" ]; then
  mkdir -p "$(dirname "$FUSIONMAP_MACHINE_LOCK")"
  exec 9>> "$FUSIONMAP_MACHINE_LOCK"
  flock -s 9
fi
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill -INT "$p" 2> /dev/null || true; done
  sleep 1
  for p in "${pids[@]}"; do kill -KILL "$p" 2> /dev/null || true; done
}
trap cleanup EXIT

start_master() {
  local port
  port=$($py -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
  export ROS_MASTER_URI=http://127.0.0.1:$port ROS_HOSTNAME=127.0.0.1 ROS_HOME=$PWD/home ROS_LOG_DIR=$PWD/log
  rosmaster --core -p "$port" > master.log 2>&1 &
  pids+=($!)
  for _ in $(seq 100); do
    $py -c 'import rosgraph; rosgraph.Master("/n").getPid()' 2> /dev/null && return 0
    sleep 0.1
  done
  echo "rosmaster did not start" >&2
  return 1
}

# Waits until a node whose name contains $2 subscribes to topic $1 (the master's system state).
wait_subscribed() {
  for _ in $(seq 200); do
    if $py - "$1" "$2" << 'PYEOF'
import sys, rosgraph
state = rosgraph.Master('/ros_test_env').getSystemState()
subs = dict((t, n) for t, n in state[1])
sys.exit(0 if any(sys.argv[2] in n for n in subs.get(sys.argv[1], [])) else 1)
PYEOF
    then return 0; fi
    sleep 0.1
  done
  echo "timed out waiting for $2 to subscribe to $1" >&2
  return 1
}

# The paper robot's simulated 30 s run as its drivers' bag, with a second, standing hedgehog of
# address 9 on its IPS topic: sensors.bag in the work directory. Usage: robot_bag FUSIONMAP DECOY
robot_bag() {
  "$1" simulate --scenario paper_v030_w078 --seed 4 --duration 30 --out sim > sim.log 2>&1
  "$1" sensors-to-bag sim --out robot.bag > bag.log 2>&1
  "$2" robot.bag sensors.bag 9
}

# Stops `rosbag record` (pid $1) and waits for its bag ($2) to be closed. Debian's rosbag
# wrapper (Python 3.11) can die of its own SIGINT handler ("'Handlers' object is not callable")
# after passing the signal on: its recorder child then still closes and renames the bag, after
# the wrapper has gone.
stop_recorder() {
  stop "$1"
  for _ in $(seq 100); do
    [ -f "$2" ] && [ ! -e "$2.active" ] && return 0
    sleep 0.1
  done
  echo "rosbag record left no $2" >&2
  return 1
}

# Stops a process started in the background (SIGINT, as Ctrl-C) and waits for it to end.
stop() {
  for p in "$@"; do kill -INT "$p" 2> /dev/null || true; done
  for p in "$@"; do wait "$p" || true; done
}

# Publishes /clock on from the end of bag $1: $2 steps of $3 s of clock, each after $4 s of wall
# time (the clock going on with no input after a play).
advance_clock() {
  local end
  end=$($py -c 'import rosbag, sys; b = rosbag.Bag(sys.argv[1]); print(b.get_end_time())' "$1")
  $py - "$end" "$2" "$3" "$4" << 'PYEOF'
import sys, time, rospy
from rosgraph_msgs.msg import Clock
rospy.init_node('clock_after_the_bag', anonymous=True, disable_signals=True)
pub = rospy.Publisher('/clock', Clock, queue_size=10)
t, steps, step, wall = float(sys.argv[1]), int(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4])
for _ in range(steps):
    t += step
    pub.publish(Clock(clock=rospy.Time.from_sec(t)))
    time.sleep(wall)
PYEOF
}
