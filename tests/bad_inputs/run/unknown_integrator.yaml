run:
  integrator: rk4
