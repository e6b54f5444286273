"""The TCP bridge between the glove's computer and ROS: its protocol, the server and the client."""
