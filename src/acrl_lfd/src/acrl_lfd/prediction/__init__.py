"""Chapter 5's predictions: a Horde of GVFs over the arm's signals, learned online or over bags.

:mod:`.config` reads a GVF file (signals, GVFs); :mod:`.signals` keeps the latest value of every
signal from the messages as they come; :mod:`.horde_set` groups the GVFs into Hordes that share a tile
coding and steps them on a fixed period; :mod:`.replay` feeds a bag's messages through the same path as
the node; :mod:`.returns` scores predictions against the true discounted return.
"""
