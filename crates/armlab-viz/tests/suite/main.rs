//! The integration tests of `armlab-viz`, one module per file, in one test binary (one link
//! instead of one per file).

mod meshes;
mod picture_size;
mod svg_content;
