"""MMS Player engine: MMS text -> plan -> motion -> writers. Pure computation, no I/O frameworks."""
