"""Several robots in one cell kept apart in time (issue 14; the paper's references [24], [25]).

Every robot's cycle is a sequence of *blocks* with a fixed inner timing (a segment's motion, then the
next weld's approach, process time and depart) separated by *holds* (the robot stands still at the
next segment's start) whose lengths are the waits. :mod:`ecomotion.export.timeline` builds each robot's
blocks from its trajectories; :mod:`.proximity` measures two robots' distance and bounds how far they move;
:mod:`.conflicts` finds, certified, where in time two blocks (or a block and a standing robot) come
closer than d_c; :mod:`.schedule` chooses the smallest waits (exactly, by constraint programming over
1 ms ticks) and says which meetings each wait avoids; :mod:`.certify` certifies the time-aligned
motion of all robots continuously (their displacement bounds add) and checks it densely without
the bound.
"""
