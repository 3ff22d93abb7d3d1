/*
 * translate.c: the motionstyle C ABI end to end, and its failures.
 *
 *   translate MODEL.json IN.bvh STYLE OUT.bvh
 *
 * Loads the model and the take, prints their sizes and the first values of frame 0, translates the take into
 * STYLE, then checks that bad calls fail with their status code and a message instead of crashing. Exits 0 when
 * every check holds, 1 otherwise (ci.sh runs it under valgrind).
 */
#include <stdio.h>
#include <string.h>

#include "motionstyle.h"

static int failures = 0;

static void check(int ok, const char *what) {
    if (!ok) {
        fprintf(stderr, "FAILED: %s (last error: %s)\n", what, ms_last_error());
        failures++;
    }
}

/* An error message must be set and mention `needle`. */
static void check_error(const char *what, const char *needle) {
    const char *message = ms_last_error();
    printf("  %-36s -> %s\n", what, message);
    check(message != NULL && strstr(message, needle) != NULL, what);
}

int main(int argc, char **argv) {
    if (argc != 5) {
        fprintf(stderr, "usage: %s MODEL.json IN.bvh STYLE OUT.bvh\n", argv[0]);
        return 2;
    }
    const char *model_path = argv[1], *in_path = argv[2], *style = argv[3], *out_path = argv[4];

    MsModel *model = ms_model_load(model_path);
    if (model == NULL) {
        fprintf(stderr, "%s: %s\n", model_path, ms_last_error());
        return 1;
    }
    size_t model_channels = ms_model_channels(model);
    printf("model %s: %zu channels per frame\n", model_path, model_channels);

    MsClip *clip = ms_clip_load(in_path);
    if (clip == NULL) {
        fprintf(stderr, "%s: %s\n", in_path, ms_last_error());
        ms_model_free(model);
        return 1;
    }
    size_t frames = ms_clip_frames(clip), channels = ms_clip_channels(clip);
    printf("clip %s: %zu frames x %zu channels\n", in_path, frames, channels);
    check(frames > 0 && channels == model_channels, "the take has frames and the model's channels");
    const double *first = ms_clip_frame(clip, 0);
    check(first != NULL, "frame 0 exists");
    if (first != NULL) {
        printf("frame 0:");
        for (size_t c = 0; c < channels && c < 6; c++) printf(" %.4f", first[c]);
        printf(" ...\n");
    }
    const double *last = ms_clip_frame(clip, frames - 1);
    check(last != NULL, "the last frame exists");
    if (last != NULL) check(last[channels - 1] == last[channels - 1], "the last value reads (not NaN)");

    int status = ms_translate_bvh(model, in_path, style, 1.0, out_path);
    check(status == MS_OK, "translation succeeds");
    if (status == MS_OK) {
        MsClip *out = ms_clip_load(out_path);
        check(out != NULL, "the translation reads back");
        if (out != NULL) {
            printf("wrote %s: %zu frames x %zu channels, style %s\n", out_path, ms_clip_frames(out),
                   ms_clip_channels(out), style);
            check(ms_clip_channels(out) == channels, "the translation keeps the channels");
            ms_clip_free(out);
        }
    }

    printf("error paths:\n");
    check(ms_clip_frame(clip, frames) == NULL, "frame past the end is NULL");
    check_error("ms_clip_frame(clip, frames)", "out of range");
    check(ms_model_load(NULL) == NULL, "NULL model path");
    check_error("ms_model_load(NULL)", "`path` is NULL");
    check(ms_model_load("/nonexistent/model.json") == NULL, "missing model file");
    check_error("ms_model_load(missing)", "/nonexistent/model.json");
    check(ms_model_load(in_path) == NULL, "a BVH is no model");
    check_error("ms_model_load(a BVH)", "not a model file");
    check(ms_clip_load("/nonexistent/walk.bvh") == NULL, "missing take");
    check_error("ms_clip_load(missing)", "/nonexistent/walk.bvh: No such file");
    check(ms_clip_load("walk.amc") == NULL, "an .amc needs its skeleton");
    check_error("ms_clip_load(walk.amc)", "ASF");
    check(ms_clip_load_amc("walk.amc", NULL, 0.0) == NULL, "NULL ASF path");
    check_error("ms_clip_load_amc(amc, NULL, 0)", "`asf_path` is NULL");
    check(ms_clip_load("caf\xe9.bvh") == NULL, "a path that is not UTF-8");
    check_error("ms_clip_load(not UTF-8)", "not UTF-8");
    check(ms_translate_bvh(model, in_path, "no-such-style", 1.0, out_path) == MS_ERR_UNKNOWN_STYLE,
          "unknown style");
    check_error("ms_translate_bvh(unknown style)", "unknown style `no-such-style`");
    check(ms_translate_bvh(model, in_path, style, -1.0, out_path) == MS_ERR_ARGUMENT, "negative intensity");
    check_error("ms_translate_bvh(intensity -1)", "intensity");
    check(ms_translate_bvh(model, in_path, style, 1.0, in_path) == MS_ERR_ARGUMENT, "output over the input");
    check_error("ms_translate_bvh(out = in)", "refusing to write over the input");
    check(ms_translate_bvh(NULL, in_path, style, 1.0, out_path) == MS_ERR_NULL, "NULL model");
    check_error("ms_translate_bvh(NULL model)", "`model` is NULL");
    check(ms_translate_bvh(model, NULL, style, 1.0, out_path) == MS_ERR_NULL, "NULL input path");
    check_error("ms_translate_bvh(NULL in_path)", "`in_path` is NULL");
    check(ms_translate_bvh(model, "/nonexistent/walk.bvh", style, 1.0, out_path) == MS_ERR_FILE, "missing input");
    check_error("ms_translate_bvh(missing input)", "/nonexistent/walk.bvh: No such file");
    check(ms_model_channels(NULL) == 0 && ms_clip_frames(NULL) == 0 && ms_clip_channels(NULL) == 0,
          "NULL objects have no size");
    check(ms_clip_frame(NULL, 0) == NULL, "NULL clip has no frame");
    check_error("ms_clip_frame(NULL, 0)", "`clip` is NULL");
    ms_clip_free(NULL);
    ms_model_free(NULL);

    ms_clip_free(clip);
    ms_model_free(model);
    if (failures != 0) {
        fprintf(stderr, "%d check(s) failed\n", failures);
        return 1;
    }
    printf("all checks passed\n");
    return 0;
}
