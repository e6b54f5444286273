"""The live runtime the nodes wire: the policy learning or acting online, its inputs and the live
demonstration mapping, all free of ROS so they run the same under test."""
