"""What every node of the stack does the same way; the only room of bento_common that imports rospy."""
