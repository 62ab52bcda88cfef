#include "ui/ibr_pass.h"

#include <algorithm>

#include <vtkActor2D.h>
#include <vtkCamera.h>
#include <vtkImageData.h>
#include <vtkImageMapper.h>
#include <vtkObjectFactory.h>
#include <vtkPointData.h>
#include <vtkRenderState.h>
#include <vtkRenderer.h>
#include <vtkUnsignedCharArray.h>

namespace ui {

vtkStandardNewMacro(IbrPass);

IbrPass::IbrPass() {
  // Identity mapping of 8-bit colour: window 255 around level 127.5.
  mapper_->SetInputData(image_);
  mapper_->SetColorWindow(255.0);
  mapper_->SetColorLevel(127.5);
  actor_->SetMapper(mapper_);
  actor_->SetPosition(0, 0);
}

IbrPass::~IbrPass() = default;

ibr::CameraPose IbrPass::PoseFromCamera(vtkCamera* c, int width, int height) {
  double p[3], f[3], u[3];
  c->GetPosition(p);
  c->GetFocalPoint(f);
  c->GetViewUp(u);
  ibr::CameraPose pose;
  pose.eye = {p[0], p[1], p[2]};
  pose.target = {f[0], f[1], f[2]};
  pose.up = {u[0], u[1], u[2]};
  pose.fovYDegrees = c->GetViewAngle();
  pose.width = width;
  pose.height = height;
  return pose;
}

void IbrPass::SetCamera(const ibr::CameraPose& pose, vtkCamera* c) {
  c->SetPosition(pose.eye.x, pose.eye.y, pose.eye.z);
  c->SetFocalPoint(pose.target.x, pose.target.y, pose.target.z);
  c->SetViewUp(pose.up.x, pose.up.y, pose.up.z);
  c->SetViewAngle(pose.fovYDegrees);
  c->OrthogonalizeViewUp();
}

void IbrPass::Upload(const ibr::Frame& frame, int scale) {
  const int w = frame.width(), h = frame.height(), sw = w * scale, sh = h * scale;
  image_->SetDimensions(sw, sh, 1);
  image_->AllocateScalars(VTK_UNSIGNED_CHAR, 3);
  auto* out = static_cast<uint8_t*>(image_->GetScalarPointer());
  for (int y = 0; y < sh; ++y)  // VTK's rows go bottom-up, ours top-down
    for (int x = 0; x < sw; ++x) {
      const ibr::Rgba8& c = frame.color[static_cast<size_t>(h - 1 - y / scale) * w + x / scale];
      uint8_t* p = out + (static_cast<size_t>(y) * sw + x) * 3;
      p[0] = c.r, p[1] = c.g, p[2] = c.b;
    }
  image_->Modified();
  haveImage_ = true;
  scale_ = scale;
}

void IbrPass::Render(const vtkRenderState* state) {
  this->NumberOfRenderedProps = 0;
  vtkRenderer* renderer = state->GetRenderer();
  const int* viewport = renderer->GetSize();  // device pixels
  const int scale = std::max(1, std::min(viewport[0] / width_, viewport[1] / height_));
  if (source_) {
    const ibr::CameraPose pose = PoseFromCamera(renderer->GetActiveCamera(), width_, height_);
    if (const ibr::Frame* frame = source_(pose)) {
      last_ = *frame;
      Upload(last_, scale);
    }
  }
  if (!haveImage_) return;
  if (scale != scale_) Upload(last_, scale);  // the screen changed
  actor_->RenderOverlay(renderer);
  this->NumberOfRenderedProps = 1;
  ++framesDrawn_;
}

void IbrPass::ReleaseGraphicsResources(vtkWindow* window) {
  actor_->ReleaseGraphicsResources(window);
  mapper_->ReleaseGraphicsResources(window);
}

}  // namespace ui
