"""YADE engine of the study: run_scene.py reads a scene v1 and writes run output v1.

Modules, one concept each: boot (import YADE as a module, quietly), laws (stock contact
laws, wall friction and the critical time step), scene_builder (discs, walls, piston,
engines), drive (what moves the piston: velocity, pressure, press), stress (README's grain
stress, vectorised), stress_window (means over stress_window), lw_sums and
spin_reader (the window's inputs read from YADE in bulk), window_feed (what the window is
fed each step), breakage (Coulomb-Mohr on the window means and the Apollonian
replacement), history (row schedule and row contents), stability (blow-up detector),
simulation (the step loop), run_scene (command line).
"""
