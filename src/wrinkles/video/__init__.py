"""Wrinkles from a video (paper 4.4 and its future work): the modulation curve captured from a
sequence (:mod:`.measure`)."""
