"""Positioner linkage (docs/model.md §10): the part moves during the weld so every point is welded
in a stiff pose. `model` reads the device, `kinematics` places the workpiece, `ladder` is
the dynamic programme over positioner states, `weld` the coordinated weld and `static` the
baseline with the axes held still."""
