"""Engine ``eskf``: 21-state (or 15-state) error-state Kalman filter with an RTS smoother.

The nominal navigation state (ECEF position, velocity, attitude) is advanced at the IMU
rate by the closed-form ECEF mechanization of :mod:`gino.mechanization`; a Kalman filter
estimates its errors together with the gyro and accelerometer biases (first-order
Gauss-Markov, or random walk when the correlation time is infinite) and, with
``[processing] states = 21``, their scale factors.

Observations: the GNSS position of each antenna with its lever arm (sigma from the file,
scaled by quality with ``[[gnss]] sd_scale``); GNSS velocity (``gnss_velocity = true``);
with three or more antennas and ``use_antenna_attitude`` (default), the per-epoch attitude
and IMU position of :func:`gino.alignment.three_antenna_attitude` instead of the separate
antenna positions (two antennas give heading through their two lever-armed positions);
zero velocity and zero angular rate in static windows (``zupt = true``: the run file's
``[static] windows`` and the detected ones); the non-holonomic constraint of a land
vehicle (``nhc = true``).  Every observation but the NHC passes a chi-square test on its
innovation (``outlier_test = "chi2"``, significance ``outlier_alpha`` or the threshold
``gating_chi2``); rejected ones are reported as :class:`gino.result.Outlier`.

For real consumer-grade data (docs/methods/eskf-real-data.md): the GNSS time delay as a
state (``estimate_time_offset``), the NHC boresight (``nhc_boresight``) and the body's
pitch on its suspension (``nhc_pitch_compliance``), the receiver's
velocity latency (``gnss_velocity_latency_s``), vehicle profiles that switch the land
constraints on (``vehicle``, :mod:`gino.engines.vehicles`) and noise parameters by
maximum likelihood (``estimate_noise``, :mod:`.noise`).

With ``smoother = true`` (default) a Rauch-Tung-Striebel pass over the filter's nodes
(observation epochs, at most one second apart) gives the smoothed trajectory and sigma;
the forward solution is kept in ``Result.forward`` at one epoch a second and their
difference, the separation, at every epoch in ``Result.series["separation_ned_m"]``; the
state series are then kept once a second too (``Result.series_time_s``).

The package: options, forward pass and the engine's ``run`` in :mod:`.engine`; the error
model in :mod:`.model`; the observation models in :mod:`.measurements`; the compiled loop in
:mod:`.kernels` with its argument bundles in :mod:`.bundles`; the smoother in
:mod:`.smoother`; the noise estimation in :mod:`.noise`.
"""

from .engine import ENGINE, EskfOptions, ForwardPass, forward_pass, run

__all__ = ["ENGINE", "EskfOptions", "ForwardPass", "forward_pass", "run"]
