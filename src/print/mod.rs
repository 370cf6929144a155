//! PLA route: Hilbert-filled passive layer, radial active layers, MK3S G-code.
