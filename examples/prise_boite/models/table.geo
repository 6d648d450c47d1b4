CO The default cell's table (models/objects/table.obj): 600 x 800 mm, its
   top face at z = 0 of its frame, x from -300 to 300, y from -400 to 400.
   Normals point out of the material;
OBJET table;
  PLAN dessus      POINT (0, 0, 0)    NORMALE (0, 0, 1);
  PLAN bord_avant  POINT (-300, 0, 0) NORMALE (-1, 0, 0);
  PLAN bord_gauche POINT (0, 400, 0)  NORMALE (0, 1, 0);
FINOBJET;
