"""excavate: an experiment runner for autonomous robotic excavation research.

Implements the penetrate-drag-scoop trajectory with the swivel, twist and dive primitives and the
Reactive Attractor Impedance Controller of Franceschini et al., on a PyBullet particle bed or a
UR5e over RTDE.
"""

__version__ = "0.1.0"
