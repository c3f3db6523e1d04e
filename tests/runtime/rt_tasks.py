"""Top-level task functions for the runtime tests (spawned workers import this module)."""

from __future__ import annotations

import time

import numpy as np


def draw(task: dict) -> dict:
    """A seeded computation: the result depends on the task alone."""
    time.sleep(task.get("sleep", 0.0))
    x = np.random.default_rng(task["seed"]).normal(size=task["n"])
    return {"mean": float(x.mean()), "max": x.max(), "first": x[:2], "n": task["n"]}


def fails_on_b(task: dict) -> dict:
    if task["key"] == "b":
        raise ValueError("task b is broken")
    return {"ok": True}


def study(n: int, sleep: float) -> list[dict]:
    from mapof_hybrid.runtime import task_seeds

    return [{"key": f"t{i:03d}", "seed": s, "n": 50, "sleep": sleep}
            for i, s in enumerate(task_seeds(11, n))]



def pid(task: dict) -> dict:
    """The worker's process id (a pool kept across calls answers with the same ones)."""
    import os

    time.sleep(0.05)
    return {"pid": os.getpid()}
