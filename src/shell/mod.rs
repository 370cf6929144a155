//! The thin-shell solver: mesh, reference tensors, membrane + mid-edge bending energy, Newton, measurements.
