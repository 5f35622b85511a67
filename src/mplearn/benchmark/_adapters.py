"""Adapters that enter mplearn's own models into the benchmark.

``nivf-p`` / ``nivf-elm``  :class:`mplearn.stable.NiVF` with ``L_P`` / ``L_ELM`` (Tab. 4.2
                           defaults), run with Alg. 4.3 (projection onto Omega, stop rule).
``seds``                   :class:`mplearn.baselines.SEDS` (K = 5, mse), with Alg. 4.3's
                           stop rule.
``dmp`` / ``dmp2``         :class:`mplearn.dmp.DMP` with the Ijspeert (Eq. 2.3) / Park
                           (Eq. 2.5) transformation system, closed loop: the measured
                           position replaces the DMP's own at every step, the goal
                           follows the target; done once the movement time is over and
                           the speed is below 1 mm/s.

Each import happens inside the factory, so a model that is not installed only makes its
own participant unavailable.
"""

from __future__ import annotations

import numpy as np

from mplearn.benchmark._participants import SteppingModule, VectorFieldModule, _available_if

__all__ = ["nivf_p", "nivf_elm", "seds", "dmp", "dmp2", "DMPModule"]


def _nivf(demos, lyapunov, random_state):
    from mplearn.stable import NiVF
    model = NiVF(lyapunov=lyapunov, on_unstable="ignore", random_state=random_state).fit(demos)
    box = model.box_
    return VectorFieldModule(lambda u: model.predict_relative(box.project(u)))


@_available_if(lambda: __import__("mplearn.stable").stable.NiVF)
def nivf_p(demos, *, dt, random_state=None):
    """NiVF with the P-quadratic Lyapunov candidate L_P (Sec. 3.4.1)."""
    return _nivf(demos, "pquadratic", random_state)


@_available_if(lambda: __import__("mplearn.stable").stable.NiVF)
def nivf_elm(demos, *, dt, random_state=None):
    """NiVF with the learned Lyapunov candidate L_ELM (Sec. 3.4.2)."""
    return _nivf(demos, "elm", random_state)


@_available_if(lambda: __import__("mplearn.baselines").baselines.SEDS)
def seds(demos, *, dt, random_state=None):
    """SEDS (Khansari-Zadeh & Billard 2011), v = f(x) relative to its target."""
    from mplearn.baselines import SEDS
    model = SEDS(random_state=random_state).fit(demos)
    target = model.target_
    return VectorFieldModule(lambda u: model.predict(u + target))


class DMPModule(SteppingModule):
    """A fitted :class:`mplearn.dmp.DMP` in the feedback loop (see the module docstring)."""

    def __init__(self, model, tolerance: float = 1.0, min_steps: int = 40):
        self.model, self.tolerance, self.min_steps = model, float(tolerance), int(min_steps)

    def start(self, x0, target, dt):
        return {"rollout": self.model.configure(start=x0, goal=target, dt=dt), "step": 0}

    def step(self, state, x, target, t, dt):
        rollout = state["rollout"]
        rollout.goal = np.array(target, dtype=float)
        u, _ = rollout.step(u=x, dt=dt)
        v = (u - x) / dt
        state["step"] += 1
        done = np.zeros(len(x), dtype=bool)
        if t >= rollout.duration and state["step"] > self.min_steps:
            done = np.linalg.norm(v, axis=1) < self.tolerance
            v[done] = 0.0
        return v, done


@_available_if(lambda: __import__("mplearn.dmp").dmp.DMP)
def dmp(demos, *, dt, random_state=None):
    """DMP with Ijspeert et al.'s transformation system (Eq. 2.3)."""
    from mplearn.dmp import DMP
    return DMPModule(DMP(system="ijspeert", random_state=random_state).fit(demos))


@_available_if(lambda: __import__("mplearn.dmp").dmp.DMP)
def dmp2(demos, *, dt, random_state=None):
    """DMP2 with Park et al.'s transformation system (Eq. 2.5)."""
    from mplearn.dmp import DMP
    return DMPModule(DMP(system="park", random_state=random_state).fit(demos))


