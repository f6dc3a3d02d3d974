"""The one list of per-episode log columns, and the groups of them that reports draw on."""

EPISODE_COLUMNS = ("episode", "env_steps", "sim_time_s", "return", "length", "terminated",
                   "mean_sq_action_increment", "action_increment_rate", "mean_sq_jerk",
                   "high_freq_power_fraction", "mean_sq_force", "frac_at_force_limit",
                   "temp_rise_peak", "temp_rise_mean", "forward_speed", "spin_cost")
# Columns added after stores had been written: a log without them reads them as NaN, and a
# resumed run goes on writing its log's own header, so no file mixes two layouts.
LATER_COLUMNS = ("temp_rise_peak", "temp_rise_mean", "forward_speed", "spin_cost")
# The smoothness and servo-health metrics (core.metrics): every column after the episode's
# own bookkeeping up to forward_speed.
SMOOTHNESS_COLUMNS = EPISODE_COLUMNS[EPISODE_COLUMNS.index("mean_sq_action_increment"):
                                     EPISODE_COLUMNS.index("forward_speed")]
SMOOTHNESS_PANEL = "mean_sq_action_increment"  # Fig. 3 draws it under each learning panel
SPIN_COLUMN = "spin_cost"  # what spinning cost the return (servo walkers; 0 elsewhere)
TEMPERATURE_PANEL = "temp_rise_peak"  # ... and this under that, on panels with servo health
