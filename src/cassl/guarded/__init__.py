"""The guarded approach on a real arm: `guarded_move` from FollowJointTrajectory and a wrist force sensor."""
