* included from ../inc_top.cir; includes ../inc_c.inc relative to this file
Ra a b 1k
.include ../inc_c.inc
