#!/usr/bin/env bash
# REP-105 live: a simulated run of the paper robot as its drivers' bag (sensors-to-bag) played
# into fusionmap_node with the paper robot's parameters; `rosbag record` of odometry/filtered,
# odometry/filtered_map and /tf; then check_node_output (rep105) compares them with fuse-bag's two
# estimates on the same bag and checks the TF tree map -> odom -> base_link.
#   node_rep105.sh NODE CHECKER FUSIONMAP PARAMS.yaml WORKDIR
set -euo pipefail
node=$1 checker=$2 fusionmap=$3 params=$4 work=$5
py=/usr/bin/python3   # Debian's, which has the ROS modules.
rm -rf "$work" && mkdir -p "$work"
cd "$work"
"$fusionmap" simulate --scenario paper_v030_w078 --seed 4 --duration 30 --out sim > sim.log 2>&1
"$fusionmap" sensors-to-bag sim --out sensors.bag > bag.log 2>&1
port=$($py -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
export ROS_MASTER_URI=http://127.0.0.1:$port ROS_HOSTNAME=127.0.0.1 ROS_HOME=$work/home ROS_LOG_DIR=$work/log
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill -INT "$p" 2> /dev/null || true; done
  sleep 1
  for p in "${pids[@]}"; do kill -KILL "$p" 2> /dev/null || true; done
}
trap cleanup EXIT
wait_subscribed() {
  for _ in $(seq 200); do
    if $py - "$1" "$2" << 'PYEOF'
import sys, rosgraph
state = rosgraph.Master('/node_rep105').getSystemState()
subs = dict((t, n) for t, n in state[1])
sys.exit(0 if any(sys.argv[2] in n for n in subs.get(sys.argv[1], [])) else 1)
PYEOF
    then return 0; fi
    sleep 0.1
  done
  echo "timed out waiting for $2 to subscribe to $1" >&2
  return 1
}
rosmaster --core -p "$port" > master.log 2>&1 &
pids+=($!)
for _ in $(seq 100); do
  $py -c 'import rosgraph; rosgraph.Master("/n").getPid()' 2> /dev/null && break
  sleep 0.1
done
rosparam load "$params" /fusionmap_node
# hedge_pos_a has no header: the node stamps a fix when it receives it. With the bag's clock that
# is the bag's time, as the other sensors' stamps are.
rosparam set /use_sim_time true
"$node" > node.log 2>&1 &
node_pid=$!
pids+=($node_pid)
rosbag record -O published.bag /odometry/filtered /odometry/filtered_map /tf > record.log 2>&1 &
record_pid=$!
pids+=($record_pid)
for t in /odom /imu/data /hedge_pos_a /tf_static; do wait_subscribed $t fusionmap_node; done
wait_subscribed /odometry/filtered_map record
# The IMU's mounting first (the node takes a source's mounting at its first message), then the
# sensors at twice real time, with the bag's clock.
rosbag play -q -d 2 sensors.bag --topics /tf_static > play_tf.log 2>&1
sleep 1
start=$SECONDS
rosbag play -q -r 2 -d 3 --clock sensors.bag --topics /odom /imu/data /hedge_pos_a > play.log 2>&1
echo "played sensors.bag in $((SECONDS - start)) s"
sleep 2
kill -INT "$record_pid"
wait "$record_pid" || true
kill -INT "$node_pid"
wait "$node_pid" || true
sed 's/\x1b\[[0-9;]*m//g' node.log
grep -q "absolute sources configured: map -> odom" node.log || { echo "the node did not say it runs both frames" >&2; exit 1; }
grep -q "camera_imu_optical_frame'): mounting from /tf_static" node.log || { echo "the IMU was not placed by /tf_static" >&2; exit 1; }
"$checker" published.bag sensors.bag "$params" rep105
