"""The UR5e hardware backend over RTDE (ur_rtde), with its safety checks, preview and volumes.

* :mod:`~excavate.backends.ur5e.backend`: :class:`UR5eBackend`, the :class:`Backend` for a real arm.
* :mod:`~excavate.backends.ur5e.safety`: workspace, speed, step and rotation limits (pure Python).
* :mod:`~excavate.backends.ur5e.preview`: every scoop planned and checked before a run starts.
* :mod:`~excavate.backends.ur5e.volume`: the operator's volume prompt and the optional camera.

See ``docs/hardware.md``. Nothing here is imported by the simulator path.
"""
