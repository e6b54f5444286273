"""The camera's object context: which of the task's objects the user is reaching for, from colour.

The thesis converted each frame from RGB to HSV and counted the pixels inside each object's colour
range; the object with enough pixels is the context signal of the GVFs. :mod:`.image` turns a frame of
any supported encoding into HSV, :mod:`.config` holds the colour ranges, :mod:`.objects` counts and
decides, :mod:`.calibration` learns the ranges from labelled frames, and :mod:`.overlay` draws the masks
for a person to look at.
"""
