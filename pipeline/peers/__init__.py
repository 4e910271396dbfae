"""Other codes that run the same scenes and fill the same raw dataset (``lammps``)."""
