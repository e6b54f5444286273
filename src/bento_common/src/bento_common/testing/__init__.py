"""Test and benchmark helpers of every package: launch files as roslaunch reads them, a roscore of one's own.

A launch file's test asks what roslaunch would start (``launch_files.load_launch``) without starting
it. A test that does start nodes runs them on ``roscore.private_roscore``: a master on a free port that
no lab's arm and no other test can see, with every child's output kept in a log file to quote when it
fails. Waiting on what they do is ``bento_common.waiting``.
"""
