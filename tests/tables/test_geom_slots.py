"""The kernels' named ``geom`` slots follow chainslit.tables.grid.GEOM_LAYOUT (the single source).

chainslit.tables.kernel names every slot of ``geom`` with a module-level integer (G_N, G_H, ...;
numba compiles them in as constants), then the flow's six slots from GEOM_FLOW on in the order of
chainslit.flows.KERNEL_LAYOUT.  These tests tie the names to the layouts and the layout to the
vector that TableGrid.kernel_geometry builds.
"""
import numpy as np
import pytest

from chainslit import flows
from chainslit.tables import kernel
from chainslit.tables.grid import GEOM_LAYOUT, TableGrid


def slot(name):
    return "G_" + name.upper()


def test_grid_slots_are_the_positions_of_geom_layout():
    for i, name in enumerate(GEOM_LAYOUT):
        value = getattr(kernel, slot(name))
        assert type(value) is int and value == i, name
    assert kernel.GEOM_FLOW == len(GEOM_LAYOUT)


def test_flow_slots_follow_the_grid_in_kernel_layout_order():
    for k, name in enumerate(flows.KERNEL_LAYOUT):
        value = getattr(kernel, slot(name))
        assert type(value) is int and value == kernel.GEOM_FLOW + k, name


def test_no_other_slot_names():
    names = {n for n in dir(kernel) if n.startswith("G_")}
    assert names == {slot(n) for n in GEOM_LAYOUT + flows.KERNEL_LAYOUT}


@pytest.mark.parametrize("lubricated, order", [(False, 3), (True, 1)])
def test_kernel_geometry_fills_the_named_slots(lubricated, order):
    grid = TableGrid.create(3, 4.5, 12, 10, eps_min=1e-8, tilt_floor=1e-2, floor_share=0.3)
    geom = grid.kernel_geometry(lubricated, order)
    assert geom.shape == (len(GEOM_LAYOUT),)
    tau_end, asinh_norm, jam_norm = grid.tilt_constants()
    derived = {"tau_end": tau_end, "asinh_norm": asinh_norm, "jam_norm": jam_norm,
               "lubricated": 1.0 if lubricated else 0.0, "order": float(order)}
    for name in GEOM_LAYOUT:
        want = derived[name] if name in derived else getattr(grid, name)
        assert geom[getattr(kernel, slot(name))] == want, name


def test_flow_vector_lands_in_the_flow_slots():
    grid_geom = TableGrid.create(2, 3.0, 12, 8).kernel_geometry(False)
    vec = flows.UNIT_SHEAR.kernel_vector(3.0)
    geom = np.concatenate([grid_geom, vec])       # as chainslit.tables.table.Table._bind
    assert geom.shape == (kernel.GEOM_FLOW + len(flows.KERNEL_LAYOUT),)
    for k, name in enumerate(flows.KERNEL_LAYOUT):
        assert geom[getattr(kernel, slot(name))] == vec[k]
    assert geom[kernel.G_VY1] == 1.0              # the unit shear's rate dv_y/dx
