"""Drake LeafSystems of geodmp_drake: control and sensing for the grinding station."""
