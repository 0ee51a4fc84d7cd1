//! ww-tracker: the particle-filter tracker of head and hands, publishing on Zenoh. Not implemented yet: issue 6.
