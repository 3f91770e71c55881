"""Tracking under model error: time-varying LQR and PD along the planned motions, on perturbed arms.

The planned motions are computed on the nominal model; a real arm follows them with a tracking
error. This package linearises the dynamics along a motion and computes the finite-horizon LQR
gains on the controller grid (:mod:`.lqr`), simulates the closed loop with a sampled controller on
perturbed arms (:mod:`.plant`, :mod:`.perturb`, :mod:`.simulate`), and measures what the tracked
motion keeps: its joint and TCP deviation and its clearance, densely (:mod:`.measure`,
:mod:`.evaluate`).

Above the dynamics, the robot and the geometry; nothing here imports the steps' solvers. This file
imports nothing, so that a job pays only for the modules it uses.
"""
