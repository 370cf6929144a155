//! Latex route: radial strips, ribbon outline, kerf, SVG and DXF.
