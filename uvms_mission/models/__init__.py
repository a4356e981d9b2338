"""The models a step reads.

The robot (DH kinematics, the tool Jacobian, manipulability: ``robot``), the per-step snapshot
(``kinematics``), the seafloor and the altitude ray (``environment``), the vehicle pose
integrators (``integrators``), the currents (``disturbances``), the plants (``plants``) and the
registry of such kinds (``kinds``). The vehicle's dynamics are the sibling package
``uvms_mission.dynamics``. It imports ``math`` and ``base``.
"""
