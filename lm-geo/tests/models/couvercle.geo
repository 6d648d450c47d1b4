CO A lid for the example's box: a plate 10 mm thick, for the sub-assembly test;
OBJET couvercle;
  PLAN dessous POINT (0, 0, 0) NORMALE (0, 0, -1);
  PLAN dessus POINT (0, 0, 10) NORMALE (0, 0, 1);
  PLAN bord_x POINT (20, 0, 0) NORMALE (1, 0, 0);
  PLAN bord_y POINT (0, -15, 0) NORMALE (0, -1, 0);
FINOBJET;
