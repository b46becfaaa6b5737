"""Create/use/free cycles of the extension, run under valgrind by test_valgrind.py."""
import vmrheo, gc
for i in range(10):
    s = vmrheo.Simulation({"tissue.N": 16})
    s.prepare(time_hot=0.5)
    s.run(steps=20); s.step(3)
    _ = (s.positions, s.edges, s.cells, s.cell_polygons(), s.cell_fields(), s.stress(), s.x, s.box, s.params, s.serialize())
    c = s.copy(); del c
    p = vmrheo.Params({"tissue.N": 16}); p.to_dict(); repr(p)
    for bad in ({"tissue.N": 1}, {"nope.x": 1}):
        try: vmrheo.Params(bad)
        except ValueError: pass
    try: vmrheo.Simulation.load("/nonexistent")
    except OSError: pass
    vmrheo._core.model_classify(None, 3.9, 1e-3)
    vmrheo._core.model_flowcurve(None, 3.9, 1e-3, [1e-3, 1e-2])
gc.collect()
# the rheometer protocols (tiny) and their error paths
q = {"tissue.N": 16, "shear.frequency": 0.5}
for i in range(1):
    vmrheo.oscillate(q, [0.02, 0.05], cycles=1, transient_cycles=0, samples_per_cycle=16, time_hot=0.5,
                     table="both")
    vmrheo.creep(q, [0.05, 0.1], time=2, recovery_time=1, output_every=20, time_hot=0.5, table="both")
    vmrheo.startup(q, 0.1, strain=0.05, output_every=20, time_hot=0.5)
    vmrheo.step_strain(q, 0.01, time=1, output_every=20, time_hot=0.5)
    vmrheo.reversal(q, 0.1, strain_forward=0.05, strain_reverse=0.05, output_every=20, time_hot=0.5)
    vmrheo.hexagonal_shear_modulus(q, "virial")
    for fn, a, kw in ((vmrheo.oscillate, (), {"cycles": 0}), (vmrheo.creep, (0.0,), {}),
                      (vmrheo.startup, (0.1,), {"peak_window": 2}), (vmrheo.reversal, (0.1,), {"late_fraction": 2}),
                      (vmrheo.step_strain, (0.1,), {"nope": 1}), (vmrheo.oscillate, (-1.0,), {})):
        try: fn(q, *a, **kw)
        except (ValueError, TypeError): pass
gc.collect()
