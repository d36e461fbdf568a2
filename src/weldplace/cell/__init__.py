"""The cell around the robot and the placement of the workpiece in it."""
