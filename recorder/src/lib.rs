//! Route recording and run logs (SPEC §3, §6). Grows with issues 6 and 7.
