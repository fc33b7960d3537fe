/* png.h — a minimal PNG writer: 8-bit RGB, no compression library needed. */
#ifndef IPSIM_PNG_H
#define IPSIM_PNG_H

/* Write w x h pixels rgb[(y*w + x)*3 + c] to path.  0 ok, -1 (errno set). */
int png_write(const char *path, int w, int h, const unsigned char *rgb);

#endif
