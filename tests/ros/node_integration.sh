#!/usr/bin/env bash
# The ROS node's integration test: a rosmaster on a free port, fusionmap_node with the test2
# parameters, `rosbag play` of test2.bag into it, `rosbag record` of what it publishes; then
# check_node_output compares that with fuse-bag's result on the same bag.
#   node_integration.sh NODE CHECKER PARAMS.yaml INPUT.bag WORKDIR
set -euo pipefail
source "$(dirname "$0")/ros_test_env.sh"
node=$1 checker=$2 params=$3 input=$4 work=$5
rm -rf "$work" && mkdir -p "$work"
cd "$work"
start_master
rosparam load "$params" /fusionmap_node
# One more source, which gets only messages of the wrong type (below).
rosparam set /fusionmap_node/pose0 /wrong_type
rosparam set /fusionmap_node/pose0_config "[true, true, false, false, false, false, false, false, false, false, false, false, false, false, false]"
"$node" > node.log 2>&1 &
node_pid=$!
pids+=($node_pid)
rosbag record -O published.bag /odometry/filtered /tf > record.log 2>&1 &
record_pid=$!
pids+=($record_pid)
wait_subscribed /imu/data fusionmap_node
wait_subscribed /jackal_velocity_controller/odom fusionmap_node
wait_subscribed /wrong_type fusionmap_node
wait_subscribed /odometry/filtered record
# Twice real time, the input topics only (the bag's own /tf would mix with the node's). rosbag
# play sends nothing for 3 s after advertising (-d), so that the node is connected before the
# first message even on a loaded machine: messages sent before that are lost, not queued.
start=$SECONDS
rosbag play -q -r 2 -d 3 "$input" --topics /imu/data /jackal_velocity_controller/odom > play.log 2>&1
echo "played $input in $((SECONDS - start)) s"
sleep 2
# Bad input: half a second of IMU messages on the pose source's topic. The node must skip each
# one (wrong type), say so, and carry on; the checker then sees the estimate unchanged.
rosbag play -q -d 3 -u 0.5 "$input" --topics /imu/data /imu/data:=/wrong_type > play_bad.log 2>&1
sleep 1
stop_recorder "$record_pid" published.bag
stop "$node_pid"
sed 's/\x1b\[[0-9;]*m//g' node.log
grep -q "/wrong_type has a message of type sensor_msgs/Imu, not geometry_msgs/PoseWithCovarianceStamped" node.log \
  || { echo "the node did not report the IMU messages on its pose topic" >&2; exit 1; }
skipped=$(sed -n 's/.* estimates published, \([0-9]*\) messages skipped as unreadable.*/\1/p' node.log)
echo "messages skipped as unreadable: ${skipped:-none}"
[ "${skipped:-0}" -gt 0 ] || { echo "the node counted no unreadable message" >&2; exit 1; }
test -f published.bag || { echo "rosbag record wrote no published.bag" >&2; cat record.log >&2; exit 1; }
"$checker" published.bag "$input" "$params"
