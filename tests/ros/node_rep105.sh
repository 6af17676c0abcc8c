#!/usr/bin/env bash
# REP-105 live: a simulated run of the paper robot as its drivers' bag (sensors-to-bag), with a
# second hedgehog of another address on its IPS topic, played twice into fusionmap_node with the
# paper robot's parameters; `rosbag record` of odometry/filtered, odometry/filtered_map and /tf;
# then check_node_output (rep105) compares them with fuse-bag's two estimates on the same bag and
# checks the TF tree map -> odom -> base_link. On the way:
#   - /tf_static comes after the sensors have started (the node holds them for the IMU's mounting);
#   - the second play sends the clock back (the node restarts, reset_on_time_jump);
#   - after it the clock goes on 4 s with no input: outputs come, predicted, for max_prediction_time
#     (2 s), then stop.
# At the end, robot_localization's set_pose service (type robot_localization/SetPose) moves the
# odom estimate.
#   node_rep105.sh NODE CHECKER FUSIONMAP DECOY SET_POSE_CLIENT PARAMS.yaml WORKDIR
set -euo pipefail
source "$(dirname "$0")/ros_test_env.sh"
node=$1 checker=$2 fusionmap=$3 decoy=$4 client=$5 params=$6 work=$7
# The service's MD5 sum, as genmsg computes it from the request's md5text.
mapfile -t md5 < <("$client" --md5)
computed=$($py -c 'import hashlib, sys; print(hashlib.md5(sys.argv[1].encode()).hexdigest())' "${md5[0]}")
[ "$computed" = "${md5[1]}" ] || { echo "robot_localization/SetPose: declared MD5 ${md5[1]}, genmsg's $computed" >&2; exit 1; }
rm -rf "$work" && mkdir -p "$work"
cd "$work"
robot_bag "$fusionmap" "$decoy"
# The parameters under test: the paper robot's, with its hedgehog's address (5) and a mounting
# wait long enough for a loaded machine.
cp "$params" params.yaml
printf 'ips0_address: 5\nmounting_wait: 5.0\n' >> params.yaml
params=$work/params.yaml
start_master
rosparam load "$params" /fusionmap_node
# hedge_pos_a has no header: the node stamps a fix when it receives it. With the bag's clock that
# is the bag's time, as the other sensors' stamps are.
rosparam set /use_sim_time true
"$node" > node.log 2>&1 &
node_pid=$!
pids+=($node_pid)
rosbag record -O published.bag /odometry/filtered /odometry/filtered_map /tf /diagnostics > record.log 2>&1 &
record_pid=$!
pids+=($record_pid)
for t in /odom /imu/data /hedge_pos_a /tf_static; do wait_subscribed $t fusionmap_node; done
wait_subscribed /odometry/filtered_map record
# The sensors at twice real time with the bag's clock; the IMU's mounting (/tf_static) half a
# second after they start.
start=$SECONDS
rosbag play -q -d 3.5 sensors.bag --topics /tf_static > play_tf.log 2>&1 &
tf_pid=$!
rosbag play -q -r 2 -d 3 --clock sensors.bag --topics /odom /imu/data /hedge_pos_a > play.log 2>&1
wait $tf_pid
echo "played sensors.bag in $((SECONDS - start)) s"
sleep 1
# Again: the clock goes back to the bag's start.
rosbag play -q -r 2 -d 1 --clock sensors.bag --topics /odom /imu/data /hedge_pos_a > play2.log 2>&1
# The inputs stop; the clock goes on for 4 s from the bag's end, at twice real time.
advance_clock sensors.bag 80 0.05 0.025
sleep 1
stop_recorder "$record_pid" published.bag
"$client" /set_pose odom 1.5 -2.0 0.5
sleep 0.5
stop "$node_pid"
sed 's/\x1b\[[0-9;]*m//g' node.log
grep -q "absolute sources configured: map -> odom" node.log || { echo "the node did not say it runs both frames" >&2; exit 1; }
grep -q "camera_imu_optical_frame'): mounting from /tf_static" node.log || { echo "the IMU was not placed by /tf_static" >&2; exit 1; }
grep -q "holding the input" node.log || { echo "the node did not hold the input for the IMU's mounting" >&2; exit 1; }
grep -q "once /tf_static placed their sensors" node.log || { echo "the held messages were not fused" >&2; exit 1; }
grep -q "set_pose: the odom estimate is at (1.500, -2.000" node.log || { echo "the set_pose service did not move the odom estimate" >&2; exit 1; }
grep -q "the clock went back" node.log || { echo "the node did not restart when the clock went back" >&2; exit 1; }
grep -q "is not published until the inputs resume" node.log || { echo "no warning when the inputs stopped" >&2; exit 1; }
others=$(sed -n 's/.* invalid IPS fixes, \([0-9]*\) of other beacons.*/\1/p' node.log | tail -1)
echo "fixes of the other hedgehog skipped (map estimate, second play): ${others:-none}"
[ "${others:-0}" -gt 50 ] || { echo "the other hedgehog's fixes were not skipped" >&2; exit 1; }
"$checker" published.bag sensors.bag "$params" rep105
