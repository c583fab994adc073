"""Condition monitoring of wheel OOR (pure numpy/scipy, no ROS; docs/architecture.md section 4.9).

- :mod:`.estimate`: OOR from measured axle-box acceleration (rolling angle, angle-domain
  resampling, synchronous averaging, order spectrum, FRF inversion, per-order confidence).
- :mod:`.compare`: measured against simulated acceleration (RMS, one-third octave bands,
  correlation).
- :mod:`.reference`: the simulated reference on the track class (mean and spread over random
  tracks per speed bin), each band's z and excess over the spread (docs/decisions.md D41);
  :mod:`.reference_report` its figure and table.
- :mod:`.limits`: depot run-out limit and order/speed limits from a limits file.
- :mod:`.alerts`: per-wheel alert state machine (hysteresis, STALE) and the persisted log.
- :mod:`.forecast`: running distance left until the limit from the run-out trend.
- :mod:`.config`: the pipeline's settings, defaults from the ``monitor`` parameter schema.
- :mod:`.channels`: channel -> wheel and rolling radius; wheel ids.
- :mod:`.frf`: FRF providers (the dynamics model's, an analytic test oscillator).
- :mod:`.window`: sliding window of whole blocks of one wheel's channel.
- :mod:`.pipeline`: the per-wheel chain (window, estimate, limits, alert, forecast) of the
  ``monitor`` node and ``polywear analyze``.
- :mod:`.summary`: a wheel's last result as plain values (the ``polywear analyze`` rotation
  record, the /diagnostics key values).

Import from the submodules: the package itself imports nothing, so a node that needs only
:mod:`.alerts` does not load scipy.signal or the dynamics models.
"""
