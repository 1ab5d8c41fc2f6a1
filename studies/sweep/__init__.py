"""Design sweeps: many chisels at once, serially or on a Dask cluster.

* :mod:`.spec`: the sweep specification (TOML) and its validation;
* :mod:`.design`: the cases of a design (grid, Latin hypercube, Sobol');
* :mod:`.case`: one case, a pure function of the chisel and the options;
* :mod:`.run`: running the cases (serial or Dask), memory guard, progress, resume;
* :mod:`.store`: the per-case result store and the results table;
* :mod:`.analysis`: sensitivity indices and the good-enough map;
* :mod:`.plots`, :mod:`.report`: the sweep's figures and report.
"""
