"""The executables of the package, one module each: read the parameters, build the pure core,
wire its topics and services (scripts/<node> relays to main()). Nothing outside nodes/ defines a node."""
