"""Physics: MuJoCo models generated from robot descriptions, and running gaits in them.

* :mod:`gaitforge.sim.model` — :func:`build_mjcf` / :func:`load_model` from a robot description.
* :mod:`gaitforge.sim.numeric_ik` — damped-least-squares IK on MuJoCo's Jacobians (any leg).
* :mod:`gaitforge.sim.program` — what the servos play: joint programs, a planned walk made playable.
* :mod:`gaitforge.sim.runner` — play a joint program with PD servos; falls (the robot's rule), CoP, energy.
* :mod:`gaitforge.sim.steps` — touch-downs counted from the soles' contact forces.
* :mod:`gaitforge.sim.results` — what a run measured: step and fall logs, time series, the summary.
* :mod:`gaitforge.sim.render` — an offscreen GIF/MP4 from the tracking camera.
* :mod:`gaitforge.sim.balance` — closed-loop balance: IMU attitude PD on the stance ankles and hips; pushes.
* :mod:`gaitforge.sim.torques` — the joint torques a planned walk needs (inverse dynamics) against the servos.

Importing this package does not import MuJoCo; the submodules do.
"""
