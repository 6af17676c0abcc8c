#!/usr/bin/env bash
# robot_localization's two-node REP-105 setup, with fusionmap_node as both nodes: /local (wheels
# and IMU, world_frame odom) publishes odom -> base_link; /global (every source, the IPS too,
# world_frame map) publishes map -> odom from its estimate and /local's odom -> base_link. The
# paper robot's simulated bag is played once; check_node_output (two_nodes) compares each node's
# estimate with fuse-bag's on the same bag and checks the TF tree map -> odom -> base_link.
#   node_two_nodes.sh NODE CHECKER FUSIONMAP DECOY PARAMS.yaml WORKDIR
set -euo pipefail
source "$(dirname "$0")/ros_test_env.sh"
node=$1 checker=$2 fusionmap=$3 decoy=$4 params=$5 work=$6
rm -rf "$work" && mkdir -p "$work"
cd "$work"
robot_bag "$fusionmap" "$decoy"
# /global: the paper robot's parameters in the map frame. /local: the same without the IPS.
cp "$params" global.yaml
printf 'ips0_address: 5\nworld_frame: map\n' >> global.yaml
grep -v '^ips0' "$params" > local.yaml
start_master
rosparam load global.yaml /global/fusionmap_node
rosparam load local.yaml /local/fusionmap_node
rosparam set /use_sim_time true
"$node" __ns:=/global > global.log 2>&1 &
global_pid=$!
pids+=($global_pid)
"$node" __ns:=/local > local.log 2>&1 &
local_pid=$!
pids+=($local_pid)
rosbag record -O published.bag /local/odometry/filtered /global/odometry/filtered /tf > record.log 2>&1 &
record_pid=$!
pids+=($record_pid)
for t in /odom /imu/data /tf_static; do
  wait_subscribed $t /global/fusionmap_node
  wait_subscribed $t /local/fusionmap_node
done
wait_subscribed /hedge_pos_a /global/fusionmap_node
wait_subscribed /global/odometry/filtered record
rosbag play -q -d 2 sensors.bag --topics /tf_static > play_tf.log 2>&1
start=$SECONDS
rosbag play -q -r 2 -d 1 --clock sensors.bag --topics /odom /imu/data /hedge_pos_a > play.log 2>&1
echo "played sensors.bag in $((SECONDS - start)) s"
sleep 1
stop_recorder "$record_pid" published.bag
stop "$global_pid" "$local_pid"
sed 's/\x1b\[[0-9;]*m//g' global.log | grep -v "accepted\|mounting from"
if grep -q "no odom -> base_link" global.log; then echo "the global node missed /local's odom -> base_link" >&2; exit 1; fi
"$checker" published.bag sensors.bag local.yaml two_nodes global.yaml
