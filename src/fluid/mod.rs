//! Eulerian fluid (Eq 1-12). Work in progress: see spec/fluid.md.
