// Closes a block opened by shared_begin.h.
#ifdef __cplusplus
} // namespace gs::gpu
#endif
#undef GS_CONST
#undef GS_PUSH_BLOCK
#undef GS_PUSH_END
