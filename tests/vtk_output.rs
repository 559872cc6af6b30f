//! VTK files read back (with vtkio's own parser) to the mesh and data that were written, so ParaView
//! gets what we meant.

use porous_fsi::output::vtk::{write_rectilinear, write_unstructured, Cell, Field};
use vtkio::model::{Attribute, DataSet, Piece, VertexNumbers, Vtk};

fn values(a: &Attribute) -> (String, Vec<f64>) {
    match a {
        Attribute::DataArray(d) => (d.name.clone(), d.data.clone().cast_into::<f64>().unwrap()),
        other => panic!("unexpected attribute {other:?}"),
    }
}

#[test]
fn quad_mesh_reads_back() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("mesh_0000.vtk");
    let points = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.5], [0.0, 1.0, 0.0], [2.0, 0.0, 0.0], [2.0, 1.0, 0.0]];
    let cells = vec![vec![0, 1, 2, 3], vec![1, 4, 5, 2]];
    let disp: Vec<[f64; 3]> = (0..6).map(|i| [i as f64, 0.5, -1.0 / 3.0]).collect();
    write_unstructured(
        &path,
        "two quads",
        &points,
        Cell::Quad,
        &cells,
        &[Field::vector("displacement", &disp)],
        &[Field::scalar("thickness", vec![1e-4, 2e-4])],
    )
    .unwrap();
    let vtk = Vtk::import(&path).unwrap();
    let DataSet::UnstructuredGrid { pieces, .. } = vtk.data else { panic!("not an unstructured grid") };
    let Piece::Inline(p) = &pieces[0] else { panic!("inline piece") };
    assert_eq!(p.points.clone().cast_into::<f64>().unwrap(), points.iter().flatten().copied().collect::<Vec<_>>());
    match &p.cells.cell_verts {
        VertexNumbers::Legacy { num_cells, vertices } => {
            assert_eq!(*num_cells, 2);
            assert_eq!(vertices, &vec![4, 0, 1, 2, 3, 4, 1, 4, 5, 2]);
        }
        other => panic!("{other:?}"),
    }
    let (name, d) = values(&p.data.point[0]);
    assert_eq!(name, "displacement");
    assert_eq!(d, disp.iter().flatten().copied().collect::<Vec<_>>());
    assert_eq!(values(&p.data.cell[0]), ("thickness".to_string(), vec![1e-4, 2e-4]));
}

#[test]
fn rectilinear_grid_reads_back() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("fluid_0003.vtk");
    let (x, y, z) = ([0.0, 0.5, 1.0], [0.0, 0.1], [0.0, 0.1]);
    let rho = vec![1.0, 0.125];
    write_rectilinear(&path, "sod", [&x, &y, &z], &[Field::scalar("rho", rho.clone())]).unwrap();
    let vtk = Vtk::import(&path).unwrap();
    let DataSet::RectilinearGrid { pieces, .. } = vtk.data else { panic!("not a rectilinear grid") };
    let Piece::Inline(p) = &pieces[0] else { panic!("inline piece") };
    assert_eq!(p.coords.x.clone().cast_into::<f64>().unwrap(), x.to_vec());
    assert_eq!(values(&p.data.cell[0]), ("rho".to_string(), rho));
}
