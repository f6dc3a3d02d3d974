# The walking reward when the robot walks on a motion primitive (task=walker_gait): forward
# speed dominates; spinning (SPIN_COST · yaw rate², in servo.py) and falling cost; no alive
# bonus, so standing still earns 0 and walking faster earns more (docs/tasks.md).
alive_bonus: 0.0      # per 0.03 s (scaled with δ like the rest)
fall_penalty: -50.0   # unscaled, when the torso drops: more than a 1 m dive forward gains (1/0.03 = 33)
