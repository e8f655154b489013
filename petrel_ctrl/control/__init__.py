"""Controllers: the discrete PID and its tuner, the PID autopilots, and the OSQP MPC.

They take measurements and references and return commands; none reads a scenario file
(:mod:`petrel_ctrl.autopilots` builds them for a scenario).
"""
