"""Monte-Carlo campaigns: many flights over wind, model error and layouts, run on Dask's distributed scheduler.

``spec`` parses a campaign YAML and samples each flight's parameters (numpy Generator seeded per flight);
``layouts`` writes random worlds (SDF) and rasterises their occupancy maps; ``flight`` plans and flies one
flight in-process with the package's own cores (planner, control tick, PyBullet simulator, the monitor's
evaluation); ``runner`` distributes the flights, writes the rows (Parquet and CSV) and resumes; ``summary``
and ``plots`` report on the table. No module here imports rospy (the ``--ros`` path runs main.launch in a
subprocess, :mod:`quad_control.evaluation.runner`).
"""
