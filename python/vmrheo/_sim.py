"""The Simulation class: vmrheo._core.Simulation plus the pandas tables."""
import os

from . import _core

__all__ = ["Simulation"]


class Simulation(_core.Simulation):
    """One periodic tissue under Lees-Edwards shear (the library's ``vmr_sim``).

    Parameters
    ----------
    params : Params or dict, optional
        The parameters (keys ``section.key`` of docs/config.md). The
        simulation starts as the periodic Voronoi tessellation of
        ``tissue.N`` random points drawn from ``tissue.seed``; call
        :meth:`prepare` for the CLI's preparation protocol. Without params
        the Simulation is empty until :meth:`load` fills it.

    Notes
    -----
    The same parameters and seed give bitwise the trajectory of
    ``vmrheo run`` (``prepare()`` then ``run(steps=...)``). Long calls
    (prepare, step(n > 8), run, run_segment, minimize) release the GIL and
    stop at Ctrl-C between two steps with ``KeyboardInterrupt``; the state is
    then that of the last completed step and the Simulation stays usable.

    Arrays: ``positions``, ``edges``, ``cells``, ``cell_polygons()``,
    ``cell_stress()``, ``forces()`` and the columns of ``cell_table()`` are
    new arrays (copies: the library stores x and y apart, and polygons are
    unwrapped on the fly). ``x``, ``y`` and ``polarity`` are zero-copy,
    read-only views of the library's arrays: live (they change as the
    simulation runs) and valid as long as the Simulation (they keep it alive).
    """

    def prepare(self, params=None, **options):
        """Run the preparation protocol of ``vmrheo prepare`` / ``vmrheo run``.

        A fresh tessellation of the parameters, a hot run at ``T_hot`` for
        ``time_hot``, an instantaneous quench and a FIRE minimisation with T1s
        (``vmr_prepare``), then the start of a production run (clock at 0,
        noise stream of the run). Replaces the current state.

        Parameters
        ----------
        params : Params or dict, optional
            Parameters to prepare with (default: the simulation's). The
            ``[prepare]`` keys of a ``Params.from_ini`` file apply (those of
            the Params the Simulation was made from when params is None).
        **options
            ``T_hot`` (0.1), ``time_hot`` (100), ``force_tol`` (1e-8),
            ``max_iter`` (1000000), ``minimizer`` ('fire' or 'fire2'),
            ``t1_max_per_edge`` (10), ``t1_rounds`` (3), ``allow_unconverged``
            (0: an unconverged minimisation raises RuntimeError).

        Returns
        -------
        dict
            What the preparation did (prepare.json's fields).
        """
        return super().prepare(params, **options)

    def cell_table(self, perimeter_threshold=0.02, stress_threshold=0.02, stress_measure="sigma_xy",
                   convention="paper"):
        """Per-cell observables as a pandas DataFrame, one row per cell.

        Columns are the library's cell fields by name (observe.h): area,
        perimeter, shape_index, aspect_ratio, angle, sigma_xx, sigma_xy,
        sigma_yy, pressure, stress_measure, perimeter_class, stress_class,
        species (and polarity for ABP tissues).

        Parameters
        ----------
        perimeter_threshold, stress_threshold : float
            Thresholds of the solid-like classes (``observe.*`` of the CLI).
        stress_measure : {'sigma_xy', 'shear_magnitude', 'deviatoric_norm'}
        convention : {'paper', 'virial'}
            Stress convention of the cell stresses.

        Returns
        -------
        pandas.DataFrame
        """
        import pandas as pd

        fields = self.cell_fields(perimeter_threshold, stress_threshold, stress_measure, convention)
        df = pd.DataFrame(fields)
        for c in ("perimeter_class", "stress_class", "species"):
            if c in df:
                df[c] = df[c].astype("int64")
        df.index.name = "cell"
        return df

    def run_segment(self, out, steps=0, strain=0.0, output_every=100, checkpoint_every=0, checkpoint_wall=600.0,
                    check_every=10000, resume=False, keep_checkpoints=False):
        """A checkpointed run segment in directory ``out`` (segment.h).

        Writes ``out/timeseries.csv`` (a row every ``output_every`` steps),
        checkpoints (``checkpoint.state``) and ``out/final.state``, as
        ``vmrheo run`` does. Stopped by Ctrl-C it writes a checkpoint and
        raises KeyboardInterrupt; ``resume=True`` continues it bit for bit
        (the Simulation then receives the checkpoint's state).

        Returns
        -------
        pandas.DataFrame
            The time series of the segment (timeseries.csv).
        """
        from . import io

        os.makedirs(out, exist_ok=True)
        super().run_segment(out, steps=steps, strain=strain, output_every=output_every,
                            checkpoint_every=checkpoint_every, checkpoint_wall=checkpoint_wall,
                            check_every=check_every, resume=resume, keep_checkpoints=keep_checkpoints)
        return io.read_timeseries(os.path.join(out, "timeseries.csv"))

    __module__ = "vmrheo"

    def __repr__(self):
        try:
            return ("<vmrheo.Simulation: %d cells, step %d, time %g, strain %g>"
                    % (self.n_cells, self.step_count, self.time, self.strain))
        except RuntimeError:
            return "<vmrheo.Simulation: empty>"
