"""Tests of weldgen.export: URDF, ROS 2 JointTrajectory, ABB RAPID and the HTML view."""
