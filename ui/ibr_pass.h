// IbrPass: the VTK render pass of the GUI's main view. It takes the camera from the renderer,
// asks its source for the IBR frame of that camera (the encoder's prediction from the current
// I-frame plus the residual from R_M, or a frame of an archive, or a remote server's), and
// draws that frame into the viewport: VTK's interaction drives the camera, IBRAC makes the image.
#pragma once

#include <functional>

#include <vtkNew.h>
#include <vtkRenderPass.h>

#include "ibr/camera.h"
#include "ibr/frame.h"

class vtkActor2D;
class vtkCamera;
class vtkImageData;
class vtkImageMapper;

namespace ui {

class IbrPass : public vtkRenderPass {
 public:
  static IbrPass* New();
  vtkTypeMacro(IbrPass, vtkRenderPass);

  // Returns the frame to show for the pose (nullptr: nothing new, keep the last one).
  using Source = std::function<const ibr::Frame*(const ibr::CameraPose&)>;
  void SetSource(Source source) { source_ = std::move(source); }
  void SetFrameSize(int width, int height) { width_ = width, height_ = height; }

  void Render(const vtkRenderState* state) override;
  void ReleaseGraphicsResources(vtkWindow* window) override;

  // The pose of a VTK camera for an image of width x height (VTK's view angle is vertical).
  static ibr::CameraPose PoseFromCamera(vtkCamera* camera, int width, int height);
  static void SetCamera(const ibr::CameraPose& pose, vtkCamera* camera);
  int framesDrawn() const { return framesDrawn_; }
  // Device pixels per frame pixel in the last drawing.
  int scale() const { return scale_; }

 protected:
  IbrPass();
  ~IbrPass() override;

 private:
  IbrPass(const IbrPass&) = delete;
  void operator=(const IbrPass&) = delete;
  // Copies the frame into the image the overlay draws, each pixel `scale` x `scale` device pixels
  // (a HiDPI screen has more device pixels than the frame has).
  void Upload(const ibr::Frame& frame, int scale);
  Source source_;
  ibr::Frame last_{ibr::Camera()};
  int scale_ = 1;
  int width_ = 256, height_ = 256;
  int framesDrawn_ = 0;
  vtkNew<vtkImageData> image_;
  vtkNew<vtkImageMapper> mapper_;
  vtkNew<vtkActor2D> actor_;
  bool haveImage_ = false;
};

}  // namespace ui
