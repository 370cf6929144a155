//! Running a scene: filled in once the routes and the solver are merged.
