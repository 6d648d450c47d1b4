CO The box of the thesis' grasp (ch. 5 §5.2). Its frame is such that
   prise-boite solves to the thesis' LM version
   TRANSLAT(VECT(-1,0,-1),12.)*ROT(VZ,PI): the grip sits 12 mm from the
   frame's origin along (-1,0,-1), hence the 6*SQRT(2) in the numbers.
   Normals point out of the material. A box 40 mm wide between r3 and r2,
   r5 is a ledge 52 mm from r2, for the contradictory test. The frame's z
   axis points into the box from its top r1: the box is 40 mm high, its
   bottom face dessous at z = r1 + 40;
OBJET boite;
  PLAN r1 POINT (0, 0, 81.51471862576143) NORMALE (0, 0, -1);
  PLAN r2 POINT (11.514718625761429, 0, 0) NORMALE (1, 0, 0);
  PLAN r3 POINT (-28.48528137423857, 0, 0) NORMALE (-1, 0, 0);
  PLAN r4 POINT (0, 15, 0) NORMALE (0, -1, 0);
  PLAN r5 POINT (-40.48528137423857, 0, 0) NORMALE (-1, 0, 0);
  PLAN dessous POINT (0, 0, 121.51471862576143) NORMALE (0, 0, 1);
FINOBJET;
