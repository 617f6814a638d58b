//! OSC_POSE control.
