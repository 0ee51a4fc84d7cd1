//! ww-router: the Zenoh router with the REST and remote-api plugins linked statically. Not implemented yet: issue 5.
