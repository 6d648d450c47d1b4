CO The gripper of the thesis' grasp (ch. 5 §5.2), as lm-geo.md §1 gives it:
   face_1 is fitted to the group of that name in pince.obj;
OBJET pince;
  MAILLAGE "pince.obj";
  PLAN haut    POINT (0, 0, 40)  NORMALE (0, 0, 1);
  PLAN mors_1  POINT (-20, 0, 0) NORMALE (1, 0, 0);
  PLAN mors_2  POINT (20, 0, 0)  NORMALE (-1, 0, 0);
  PLAN face_1  FACE "face_1";
  LIGNE axe    POINT (0, 0, 0)   DIRECTION (0, 0, 1);
  POINT bout   (0, 0, 55);
FINOBJET;
