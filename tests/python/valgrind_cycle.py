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
