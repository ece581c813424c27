"""The thesis' engines: decoupled attitude and position models (thesis §4.4), solved by
Kalman filters and smoothers (``seed-kalman``, :mod:`.kalman`) or by one batch least-squares
adjustment each (``seed-batch``, :mod:`.batch`).

=====================  =======================================================================
:mod:`.model`          state and measurement equations of both models
:mod:`.params`         their noise parameters, the engines' ``[processing]`` options
:mod:`.inputs`         observations and frames: from the run's inputs to arrays, and back
:mod:`.bundles`        the named bundles of arrays the compiled kernels take
:mod:`.filter_steps`   per-epoch filter and smoother steps shared by both filters
:mod:`.attitude_filter`, :mod:`.position_filter`  the compiled filters and smoothers
:mod:`.assembly`       the chunked assembly of the batch solution's normal equations
:mod:`.attitude_batch`, :mod:`.position_batch`  the normal equations of each model
:mod:`.snooping`       data snooping of the batch solution (w-test), kept components
:mod:`.result`         the solutions and their :class:`gino.result.Result`
=====================  =======================================================================
"""
