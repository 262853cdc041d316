"""Seeing a flight: frames of a logged run drawn headless, as GIF/MP4 and still PNGs.

``flexair.viz.animate.animate_flight`` picks a renderer: MuJoCo's offscreen renderer (EGL or
OSMesa, in a child process) when it works on this machine, else a matplotlib 3-D drawing that
needs no OpenGL. ``flexair.viz.scene`` holds what both draw.
"""
